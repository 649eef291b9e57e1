#pragma once
// A semap cloud as an Open3D one (points and normals), for the benchmarks' Open3D peers.
#include <open3d/geometry/PointCloud.h>

#include "semap/common/pointcloud.hpp"

namespace semap::bench {

inline open3d::geometry::PointCloud to_open3d(const PointCloud& cloud) {
  open3d::geometry::PointCloud out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    out.points_.push_back(cloud.points[i].cast<double>());
    if (cloud.has_normals()) out.normals_.push_back(cloud.normals[i].cast<double>());
  }
  return out;
}

}  // namespace semap::bench
