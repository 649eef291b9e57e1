#pragma once
// A small synthetic scan with exact truth, for the quick-start pipeline and the tests until
// the kitchen simulator exists: the corner of a room (floor, two walls), a table top and a
// ball on it, seen from one sensor position, with range noise and scattered outliers.
#include <cstdint>
#include <string>
#include <vector>

#include "semap/common/pointcloud.hpp"

namespace semap::generate_cloud {

struct Params {
  std::int64_t points = 60000;     // surface points before outliers
  double noise_sigma = 0.003;      // m, along the surface normal
  double outlier_fraction = 0.02;  // extra points uniform in the room's box
  std::uint64_t seed = 0;
};

struct Truth {
  std::vector<std::string> surface_names;  // label k names surface_names[k - 1]; 0 = outlier
  std::vector<std::uint32_t> labels;       // per point
  std::vector<Eigen::Vector3f> normals;    // per point, true surface normal (zero for outliers)
};

// Points, colour per surface, sensor origin; `truth` receives the labels and normals.
PointCloud generate(const Params& params, Truth& truth);

}  // namespace semap::generate_cloud
