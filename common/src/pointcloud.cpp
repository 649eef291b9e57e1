#include "semap/common/pointcloud.hpp"

#include "semap/common/error.hpp"

namespace semap {

PointCloud PointCloud::subset(const std::vector<std::size_t>& keep) const {
  PointCloud out;
  out.sensor_origin = sensor_origin;
  out.sensor_orientation = sensor_orientation;
  out.points.reserve(keep.size());
  for (std::size_t i : keep) out.points.push_back(points[i]);
  if (has_rgb()) for (std::size_t i : keep) out.rgb.push_back(rgb[i]);
  if (has_normals()) for (std::size_t i : keep) out.normals.push_back(normals[i]);
  if (!curvature.empty()) for (std::size_t i : keep) out.curvature.push_back(curvature[i]);
  if (has_labels()) for (std::size_t i : keep) out.labels.push_back(labels[i]);
  if (!flags.empty()) for (std::size_t i : keep) out.flags.push_back(flags[i]);
  out.width = std::uint32_t(out.points.size());
  out.height = 1;
  return out;
}

void PointCloud::check_consistent() const {
  const std::size_t n = points.size();
  auto check = [&](std::size_t size, const char* what) {
    if (size != 0 && size != n)
      throw InternalError(std::string("point cloud has ") + std::to_string(size) + " " + what + " for " + std::to_string(n) + " points");
  };
  check(rgb.size(), "colours");
  check(normals.size(), "normals");
  check(curvature.size(), "curvatures");
  check(labels.size(), "labels");
  check(flags.size(), "flags");
}

}  // namespace semap
