#include "semap/common/hdf5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <mutex>

#include "semap/common/error.hpp"

namespace semap {
namespace {

// HDF5 prints its error stack to stderr by default; semap reports its own one-line errors.
void silence_hdf5() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

// Closes an hid_t with the right H5*close when it leaves scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  ~Handle() { if (id_ >= 0) closer_(id_); }
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

template <typename T> hid_t native_type();
template <> hid_t native_type<float>() { return H5T_NATIVE_FLOAT; }
template <> hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t native_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <> hid_t native_type<std::uint32_t>() { return H5T_NATIVE_UINT32; }
template <> hid_t native_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> hid_t native_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }

template <typename T> const char* type_name();
template <> const char* type_name<float>() { return "float32"; }
template <> const char* type_name<double>() { return "float64"; }
template <> const char* type_name<std::int32_t>() { return "int32"; }
template <> const char* type_name<std::uint32_t>() { return "uint32"; }
template <> const char* type_name<std::int64_t>() { return "int64"; }
template <> const char* type_name<std::uint8_t>() { return "uint8"; }

// Whether the stored type is the requested one (class, size and sign all equal).
template <typename T>
bool same_type(hid_t stored) {
  return H5Tequal(stored, native_type<T>()) > 0;
}

// Object creation without timestamps so that equal content gives equal bytes.
Handle untimed_plist(hid_t cls) {
  Handle plist(H5Pcreate(cls), H5Pclose);
  H5Pset_obj_track_times(plist.get(), false);
  return plist;
}

std::string parent_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == 0 || slash == std::string::npos ? "/" : path.substr(0, slash);
}

}  // namespace

H5File H5File::create(const std::filesystem::path& path) {
  silence_hdf5();
  Handle fcpl = untimed_plist(H5P_FILE_CREATE);
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // The oldest format that holds our data: stable bytes across library versions.
  H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_EARLIEST, H5F_LIBVER_V18);
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get());
  if (id < 0) throw InternalError("cannot create HDF5 file " + path.string());
  return H5File(path, id);
}

H5File H5File::open_read(const std::filesystem::path& path) {
  silence_hdf5();
  if (!std::filesystem::is_regular_file(path)) throw InputError(path.string(), "file not found");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path.string(), "not an HDF5 file (or truncated)");
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw InputError(path.string(), "cannot open HDF5 file (corrupt or truncated)");
  return H5File(path, id);
}

H5File::H5File(H5File&& other) noexcept : path_(std::move(other.path_)), id_(other.id_) { other.id_ = -1; }

H5File& H5File::operator=(H5File&& other) noexcept {
  if (this != &other) {
    close();
    path_ = std::move(other.path_);
    id_ = other.id_;
    other.id_ = -1;
  }
  return *this;
}

H5File::~H5File() {
  if (id_ >= 0) H5Fclose(hid_t(id_));
}

void H5File::close() {
  if (id_ >= 0) {
    const herr_t status = H5Fclose(hid_t(id_));
    id_ = -1;
    if (status < 0) throw InternalError("cannot close HDF5 file " + path_.string());
  }
}

bool H5File::exists(const std::string& path) const {
  if (path == "/") return true;
  // Every prefix must exist before H5Lexists may be asked about the next level.
  std::size_t pos = 1;
  while (true) {
    const auto next = path.find('/', pos);
    const std::string prefix = path.substr(0, next);
    if (H5Lexists(hid_t(id_), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) return true;
    pos = next + 1;
  }
}

void H5File::create_group(const std::string& path) {
  if (exists(path)) return;
  const std::string parent = parent_of(path);
  if (!exists(parent)) create_group(parent);
  Handle gcpl = untimed_plist(H5P_GROUP_CREATE);
  Handle group(H5Gcreate2(hid_t(id_), path.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
  if (!group.valid()) throw InternalError("cannot create group " + path + " in " + path_.string());
}

std::vector<std::string> H5File::list(const std::string& group) const {
  if (!exists(group)) throw InputError(path_.string(), "missing group " + group);
  Handle g(H5Gopen2(hid_t(id_), group.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) throw InputError(path_.string(), group + " is not a group");
  H5G_info_t info;
  // A corrupt file can make these fail or claim absurd counts (found by fuzz_hdf5): an input
  // error, not a length_error or a loop over a billion links.
  if (H5Gget_info(g.get(), &info) < 0 || info.nlinks > 1000000) throw InputError(path_.string(), "group " + group + " cannot be read (corrupt)");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0 || size > 4096) throw InputError(path_.string(), "a link name in group " + group + " cannot be read (corrupt)");
    std::string name(std::size_t(size), '\0');
    H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), std::size_t(size) + 1, H5P_DEFAULT);
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

DatasetInfo H5File::info(const std::string& path) const {
  const std::string file = path_.string();
  if (!exists(path)) throw InputError(file, "missing dataset " + path);
  Handle dataset(H5Dopen2(hid_t(id_), path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) throw InputError(file, path + " is not a dataset");
  DatasetInfo out{path, "other", {}};
  Handle type(H5Dget_type(dataset.get()), H5Tclose);
  if (same_type<float>(type.get())) out.type = "float32";
  else if (same_type<double>(type.get())) out.type = "float64";
  else if (same_type<std::int32_t>(type.get())) out.type = "int32";
  else if (same_type<std::uint32_t>(type.get())) out.type = "uint32";
  else if (same_type<std::int64_t>(type.get())) out.type = "int64";
  else if (same_type<std::uint8_t>(type.get())) out.type = "uint8";
  Handle space(H5Dget_space(dataset.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0 || rank > 8) throw InputError(file, "dataset " + path + " has an unreadable shape");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  out.dims.assign(dims.begin(), dims.end());
  return out;
}

std::vector<DatasetInfo> H5File::datasets() const {
  std::vector<DatasetInfo> out;
  std::vector<std::string> groups = {"/"};
  while (!groups.empty()) {
    const std::string group = groups.back();
    groups.pop_back();
    for (const auto& name : list(group)) {
      const std::string path = (group == "/" ? "" : group) + "/" + name;
      // Opening tells the object's kind without version-dependent H5Oget_info signatures.
      if (Handle g(H5Gopen2(hid_t(id_), path.c_str(), H5P_DEFAULT), H5Gclose); g.valid()) groups.push_back(path);
      else if (Handle d(H5Dopen2(hid_t(id_), path.c_str(), H5P_DEFAULT), H5Dclose); d.valid()) out.push_back(info(path));
    }
  }
  std::sort(out.begin(), out.end(), [](const DatasetInfo& a, const DatasetInfo& b) { return a.path < b.path; });
  return out;
}

template <typename T>
void H5File::write(const std::string& path, const std::vector<T>& data, const std::vector<std::uint64_t>& dims) {
  std::uint64_t total = 1;
  for (auto d : dims) total *= d;
  if (total != data.size()) throw InternalError("dataset " + path + ": shape does not match the data size");
  create_group(parent_of(path));
  std::vector<hsize_t> h5dims(dims.begin(), dims.end());
  Handle space(H5Screate_simple(int(h5dims.size()), h5dims.data(), nullptr), H5Sclose);
  Handle dcpl = untimed_plist(H5P_DATASET_CREATE);
  Handle dataset(H5Dcreate2(hid_t(id_), path.c_str(), native_type<T>(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                 H5Dclose);
  if (!dataset.valid()) throw InternalError("cannot create dataset " + path + " in " + path_.string());
  if (!data.empty() && H5Dwrite(dataset.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw InternalError("cannot write dataset " + path + " in " + path_.string());
}

template <typename T>
Array<T> H5File::read(const std::string& path) const {
  const std::string file = path_.string();
  if (!exists(path)) throw InputError(file, "missing dataset " + path);
  Handle dataset(H5Dopen2(hid_t(id_), path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) throw InputError(file, path + " is not a dataset");
  Handle type(H5Dget_type(dataset.get()), H5Tclose);
  if (!same_type<T>(type.get())) throw InputError(file, "dataset " + path + " is not of type " + type_name<T>());
  Handle space(H5Dget_space(dataset.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0 || rank > 8) throw InputError(file, "dataset " + path + " has an unreadable shape");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  Array<T> out;
  std::uint64_t total = 1;
  // semap writes contiguous, uncompressed datasets, so a valid one is never larger than its
  // file: a lying shape cannot make us allocate more than that.
  const std::uint64_t limit = std::filesystem::file_size(path_) / sizeof(T) + 1;
  for (auto d : dims) {
    out.dims.push_back(d);
    if (d != 0 && total > limit / d) throw InputError(file, "dataset " + path + " declares more data than the file holds");
    total *= d;
  }
  out.data.resize(total);
  if (total > 0 && H5Dread(dataset.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data.data()) < 0)
    throw InputError(file, "cannot read dataset " + path + " (corrupt or truncated)");
  return out;
}

#define SEMAP_H5_INSTANTIATE(T)                                                                                       \
  template void H5File::write<T>(const std::string&, const std::vector<T>&, const std::vector<std::uint64_t>&); \
  template Array<T> H5File::read<T>(const std::string&) const;
SEMAP_H5_INSTANTIATE(float)
SEMAP_H5_INSTANTIATE(double)
SEMAP_H5_INSTANTIATE(std::int32_t)
SEMAP_H5_INSTANTIATE(std::uint32_t)
SEMAP_H5_INSTANTIATE(std::int64_t)
SEMAP_H5_INSTANTIATE(std::uint8_t)
#undef SEMAP_H5_INSTANTIATE

namespace {

template <typename Write>
void write_attribute(hid_t file, const std::filesystem::path& path, const std::string& object, const std::string& name,
                     hid_t type, Write&& write) {
  Handle obj(H5Oopen(file, object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid()) throw InternalError("cannot open " + object + " in " + path.string());
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.valid() || write(attr.get()) < 0)
    throw InternalError("cannot write attribute " + name + " on " + object + " in " + path.string());
}

// Opens an attribute for reading, naming the file and attribute when it is missing.
Handle open_attribute(hid_t file, const std::filesystem::path& path, const std::string& object, const std::string& name) {
  Handle obj(H5Oopen(file, object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid() || H5Aexists(obj.get(), name.c_str()) <= 0)
    throw InputError(path.string(), "missing attribute " + name + " on " + object);
  return Handle(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
}

}  // namespace

void H5File::set_attribute(const std::string& object, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1));
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  write_attribute(hid_t(id_), path_, object, name, type.get(),
                  [&](hid_t attr) { return H5Awrite(attr, type.get(), value.empty() ? "" : value.data()); });
}

void H5File::set_attribute(const std::string& object, const std::string& name, std::int64_t value) {
  write_attribute(hid_t(id_), path_, object, name, H5T_STD_I64LE,
                  [&](hid_t attr) { return H5Awrite(attr, H5T_NATIVE_INT64, &value); });
}

void H5File::set_attribute(const std::string& object, const std::string& name, double value) {
  write_attribute(hid_t(id_), path_, object, name, H5T_IEEE_F64LE,
                  [&](hid_t attr) { return H5Awrite(attr, H5T_NATIVE_DOUBLE, &value); });
}

bool H5File::has_attribute(const std::string& object, const std::string& name) const {
  if (!exists(object)) return false;
  Handle obj(H5Oopen(hid_t(id_), object.c_str(), H5P_DEFAULT), H5Oclose);
  return obj.valid() && H5Aexists(obj.get(), name.c_str()) > 0;
}

std::string H5File::string_attribute(const std::string& object, const std::string& name) const {
  Handle attr = open_attribute(hid_t(id_), path_, object, name);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    throw InputError(path_.string(), "attribute " + name + " on " + object + " is not a fixed-length string");
  const std::size_t size = H5Tget_size(type.get());
  std::string value(size, '\0');
  if (H5Aread(attr.get(), type.get(), value.data()) < 0)
    throw InputError(path_.string(), "cannot read attribute " + name + " on " + object);
  while (!value.empty() && value.back() == '\0') value.pop_back();
  return value;
}

std::int64_t H5File::integer_attribute(const std::string& object, const std::string& name) const {
  Handle attr = open_attribute(hid_t(id_), path_, object, name);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_INTEGER)
    throw InputError(path_.string(), "attribute " + name + " on " + object + " is not an integer");
  std::int64_t value = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, &value) < 0)
    throw InputError(path_.string(), "cannot read attribute " + name + " on " + object);
  return value;
}

double H5File::real_attribute(const std::string& object, const std::string& name) const {
  Handle attr = open_attribute(hid_t(id_), path_, object, name);
  double value = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value) < 0)
    throw InputError(path_.string(), "cannot read attribute " + name + " on " + object);
  return value;
}

}  // namespace semap
