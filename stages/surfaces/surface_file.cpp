#include "surface_file.hpp"

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/text.hpp"

namespace semap::surfaces {

SurfaceFile stored_surfaces(const std::vector<Surface>& surfaces, const Frame& frame, bool single_cloud, std::vector<std::string> scan_names) {
  SurfaceFile out;
  out.frame = frame;
  out.single_cloud = single_cloud;
  out.scan_names = std::move(scan_names);
  for (const auto& s : surfaces) {
    StoredSurface stored;
    stored.height = s.height, stored.area = s.area, stored.hull_area = s.hull_area, stored.normal = s.normal, stored.hull = s.hull;
    stored.points = std::int64_t(s.points.size());
    stored.scans = s.scans;
    if (single_cloud) stored.indices = s.indices;
    out.surfaces.push_back(std::move(stored));
  }
  return out;
}

void write_surface_file(H5File& file, const SurfaceFile& stored) {
  std::vector<double> height, normal, area, hull_area, hull, frame_rows;
  std::vector<std::int64_t> hull_offsets{0}, scan_offsets{0}, index_offsets{0}, points;
  std::vector<std::int32_t> scan_ids;
  std::vector<std::uint32_t> indices;
  for (const auto& s : stored.surfaces) {
    height.push_back(s.height), area.push_back(s.area), hull_area.push_back(s.hull_area), points.push_back(s.points);
    normal.insert(normal.end(), {s.normal.x(), s.normal.y(), s.normal.z()});
    for (const auto& q : s.hull) hull.insert(hull.end(), {q.x(), q.y()});
    hull_offsets.push_back(std::int64_t(hull.size() / 2));
    scan_ids.insert(scan_ids.end(), s.scans.begin(), s.scans.end());
    scan_offsets.push_back(std::int64_t(scan_ids.size()));
    indices.insert(indices.end(), s.indices.begin(), s.indices.end());
    index_offsets.push_back(std::int64_t(indices.size()));
  }
  for (const auto& v : {stored.frame.e0, stored.frame.e1, stored.frame.up}) frame_rows.insert(frame_rows.end(), {v.x(), v.y(), v.z()});
  const std::uint64_t n = stored.surfaces.size();
  file.write("/height", height, {n});
  file.write("/normal", normal, {n, 3});
  file.write("/area", area, {n});
  file.write("/hull_area", hull_area, {n});
  file.write("/points", points, {n});
  file.write("/hull", hull, {hull.size() / 2, 2});
  file.write("/hull_offsets", hull_offsets, {n + 1});
  file.write("/scans", scan_ids, {scan_ids.size()});
  file.write("/scan_offsets", scan_offsets, {n + 1});
  file.write("/indices", indices, {indices.size()});
  file.write("/index_offsets", index_offsets, {n + 1});
  file.write("/frame", frame_rows, {3, 3});
  std::string joined;
  for (const auto& name : stored.scan_names) joined += (joined.empty() ? "" : ",") + name;
  file.set_attribute("/scans", "names", joined);
  file.set_attribute("/", "mode", stored.single_cloud ? "cloud" : "map");
}

SurfaceFile read_surface_file(const std::filesystem::path& path) {
  const H5File file = H5File::open_read(path);
  check_schema(file, "surfaces");
  const auto height = file.read<double>("/height").data, area = file.read<double>("/area").data, hull = file.read<double>("/hull").data;
  const auto hull_area = file.read<double>("/hull_area").data, normal = file.read<double>("/normal").data;
  const auto points = file.read<std::int64_t>("/points").data;
  const auto hull_offsets = file.read<std::int64_t>("/hull_offsets").data, index_offsets = file.read<std::int64_t>("/index_offsets").data;
  const auto scan_offsets = file.read<std::int64_t>("/scan_offsets").data;
  const auto scan_ids = file.read<std::int32_t>("/scans").data;
  const auto indices = file.read<std::uint32_t>("/indices").data;
  const auto frame = file.read<double>("/frame").data;
  const std::size_t n = height.size();
  if (area.size() != n || hull_area.size() != n || points.size() != n || normal.size() != 3 * n || hull_offsets.size() != n + 1 ||
      index_offsets.size() != n + 1 || scan_offsets.size() != n + 1 || frame.size() != 9)
    throw InputError(path.string(), "its per-surface datasets, offsets or frame do not fit its " + std::to_string(n) + " surfaces");
  // Offsets start at 0, never fall, and end inside their arrays.
  auto check_offsets = [&](const std::vector<std::int64_t>& offsets, std::size_t size, const char* what) {
    if (offsets.front() != 0 || std::size_t(offsets.back()) > size)
      throw InputError(path.string(), std::string("/") + what + "_offsets run outside /" + what);
    for (std::size_t k = 0; k < n; ++k)
      if (offsets[k + 1] < offsets[k]) throw InputError(path.string(), std::string("/") + what + "_offsets fall");
  };
  check_offsets(hull_offsets, hull.size() / 2, "hull");
  check_offsets(index_offsets, indices.size(), "index");
  check_offsets(scan_offsets, scan_ids.size(), "scan");
  SurfaceFile out;
  out.frame.e0 = {frame[0], frame[1], frame[2]}, out.frame.e1 = {frame[3], frame[4], frame[5]}, out.frame.up = {frame[6], frame[7], frame[8]};
  out.single_cloud = file.has_attribute("/", "mode") && file.string_attribute("/", "mode") == "cloud";
  if (file.has_attribute("/scans", "names")) {
    const std::string joined = file.string_attribute("/scans", "names");
    if (!joined.empty()) out.scan_names = split(joined, ',');
  }
  for (std::size_t k = 0; k < n; ++k) {
    StoredSurface s;
    s.height = height[k], s.area = area[k], s.hull_area = hull_area[k], s.points = points[k];
    s.normal = {normal[3 * k], normal[3 * k + 1], normal[3 * k + 2]};
    for (auto i = hull_offsets[k]; i < hull_offsets[k + 1]; ++i) s.hull.emplace_back(hull[std::size_t(2 * i)], hull[std::size_t(2 * i + 1)]);
    for (auto i = scan_offsets[k]; i < scan_offsets[k + 1]; ++i) s.scans.push_back(scan_ids[std::size_t(i)]);
    s.indices.assign(indices.begin() + index_offsets[k], indices.begin() + index_offsets[k + 1]);
    out.surfaces.push_back(std::move(s));
  }
  return out;
}

}  // namespace semap::surfaces
