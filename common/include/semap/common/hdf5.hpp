#pragma once
// A small RAII layer over HDF5's C API: the only place semap talks to HDF5. Files are
// written without object timestamps, so equal content gives byte-identical files. Every
// failure to find or read something names the file and the object.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace semap {

using hid_handle = std::int64_t;  // hid_t, without including hdf5.h here

struct DatasetInfo {
  std::string path;
  std::string type;  // "float32", "uint32", ... or "other"
  std::vector<std::uint64_t> dims;
};

template <typename T>
struct Array {
  std::vector<T> data;
  std::vector<std::uint64_t> dims;
  std::uint64_t dim(std::size_t i) const { return i < dims.size() ? dims[i] : 0; }
};

class H5File {
 public:
  static H5File create(const std::filesystem::path& path);     // truncates
  static H5File open_read(const std::filesystem::path& path);  // InputError if not HDF5
  H5File(H5File&& other) noexcept;
  H5File& operator=(H5File&& other) noexcept;
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  ~H5File();

  const std::filesystem::path& path() const { return path_; }
  void close();  // flushes; further use is an error

  // Objects are addressed by absolute path ("/scans/0/points"); groups are made as needed.
  void create_group(const std::string& path);
  bool exists(const std::string& path) const;
  std::vector<std::string> list(const std::string& group) const;  // member names, sorted
  DatasetInfo info(const std::string& path) const;                 // InputError if not a dataset
  std::vector<DatasetInfo> datasets() const;                       // every dataset, by path

  template <typename T>
  void write(const std::string& path, const std::vector<T>& data, const std::vector<std::uint64_t>& dims);
  template <typename T>
  Array<T> read(const std::string& path) const;  // InputError: missing, wrong type

  // Attributes on any object ("/" is the root group).
  void set_attribute(const std::string& object, const std::string& name, const std::string& value);
  void set_attribute(const std::string& object, const std::string& name, std::int64_t value);
  void set_attribute(const std::string& object, const std::string& name, double value);
  bool has_attribute(const std::string& object, const std::string& name) const;
  std::string string_attribute(const std::string& object, const std::string& name) const;
  std::int64_t integer_attribute(const std::string& object, const std::string& name) const;
  double real_attribute(const std::string& object, const std::string& name) const;

 private:
  H5File(std::filesystem::path path, hid_handle id) : path_(std::move(path)), id_(id) {}
  std::filesystem::path path_;
  hid_handle id_ = -1;
};

// Instantiated in hdf5.cpp for these element types.
extern template void H5File::write<float>(const std::string&, const std::vector<float>&, const std::vector<std::uint64_t>&);
extern template void H5File::write<double>(const std::string&, const std::vector<double>&, const std::vector<std::uint64_t>&);
extern template void H5File::write<std::int32_t>(const std::string&, const std::vector<std::int32_t>&, const std::vector<std::uint64_t>&);
extern template void H5File::write<std::uint32_t>(const std::string&, const std::vector<std::uint32_t>&, const std::vector<std::uint64_t>&);
extern template void H5File::write<std::int64_t>(const std::string&, const std::vector<std::int64_t>&, const std::vector<std::uint64_t>&);
extern template void H5File::write<std::uint8_t>(const std::string&, const std::vector<std::uint8_t>&, const std::vector<std::uint64_t>&);
extern template Array<float> H5File::read<float>(const std::string&) const;
extern template Array<double> H5File::read<double>(const std::string&) const;
extern template Array<std::int32_t> H5File::read<std::int32_t>(const std::string&) const;
extern template Array<std::uint32_t> H5File::read<std::uint32_t>(const std::string&) const;
extern template Array<std::int64_t> H5File::read<std::int64_t>(const std::string&) const;
extern template Array<std::uint8_t> H5File::read<std::uint8_t>(const std::string&) const;

}  // namespace semap
