#pragma once
// A small kitchen room made of sampled rectangles with known geometry, for the interpretation
// stages: floor, ceiling and four walls; a counter run whose front plane holds two fronts of
// different colours, each with a bar handle, and a knob; a counter top over it; a table; a shelf
// board beside a side panel. Optionally turned about z (the map frame need not be the room's).
#include <Eigen/Geometry>
#include <cmath>

#include "semap/common/pointcloud.hpp"
#include "semap/common/random.hpp"

namespace semap::testing {

struct SyntheticRoom {
  PointCloud cloud;
  Eigen::Isometry3d world_from_room = Eigen::Isometry3d::Identity();
  // Truth in room coordinates.
  static constexpr double kFrontY = 0.6, kCounterHeight = 0.9, kTableHeight = 0.75, kCeiling = 2.6;
  static constexpr double kFrontLow = 0.1, kFrontHigh = 0.86;
  static constexpr double kFrontSplit = 1.5;  // x where the two fronts meet (0.5-1.5, 1.5-2.5)
  Eigen::Vector3d handle_centre[2] = {{1.0, kFrontY + 0.04, 0.7}, {2.0, kFrontY + 0.04, 0.7}};
  Eigen::Vector3d knob_centre{2.3, kFrontY + 0.03, 0.3};
};

// Samples the rectangle origin + s u + t v (s, t in [0, 1]) every `spacing`, normal n.
inline void add_rectangle(PointCloud& c, const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                          const Eigen::Vector3d& n, double spacing, std::uint32_t rgb, Rng& rng, double noise) {
  const int nu = std::max(1, int(u.norm() / spacing)), nv = std::max(1, int(v.norm() / spacing));
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j <= nv; ++j) {
      const Eigen::Vector3d p = origin + u * (double(i) / nu) + v * (double(j) / nv) + n * rng.normal(0, noise);
      c.points.push_back(p.cast<float>());
      c.normals.push_back(n.cast<float>());
      c.rgb.push_back(rgb);
    }
}

inline SyntheticRoom synthetic_room(double yaw = 0.0, double noise = 0.003, std::uint64_t seed = 1) {
  SyntheticRoom room;
  Rng rng(seed);
  PointCloud& c = room.cloud;
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const double W = 5, D = 4, H = SyntheticRoom::kCeiling, s = 0.04;
  const std::uint32_t wall = pack_rgb(235, 235, 225), red = pack_rgb(190, 50, 40), blue = pack_rgb(40, 60, 170), dark = pack_rgb(30, 30, 30);
  add_rectangle(c, {0, 0, 0}, W * X, D * Y, Z, s, pack_rgb(140, 110, 80), rng, noise);  // floor
  add_rectangle(c, {0, 0, H}, W * X, D * Y, -Z, s, pack_rgb(250, 250, 250), rng, noise);  // ceiling
  add_rectangle(c, {0, 0, 0}, W * X, H * Z, Y, s, wall, rng, noise);                        // wall y = 0
  add_rectangle(c, {0, D, 0}, W * X, H * Z, -Y, s, wall, rng, noise);                       // wall y = D
  add_rectangle(c, {0, 0, 0}, D * Y, H * Z, X, s, wall, rng, noise);                        // wall x = 0
  add_rectangle(c, {W, 0, 0}, D * Y, H * Z, -X, s, wall, rng, noise);                       // wall x = W
  const double f = 0.02, fy = SyntheticRoom::kFrontY, lo = SyntheticRoom::kFrontLow, hi = SyntheticRoom::kFrontHigh;
  add_rectangle(c, {0.5, fy, lo}, 1.0 * X, (hi - lo) * Z, Y, f, red, rng, noise);   // front 1
  add_rectangle(c, {1.5, fy, lo}, 1.0 * X, (hi - lo) * Z, Y, f, blue, rng, noise);  // front 2
  add_rectangle(c, {0.5, 0, SyntheticRoom::kCounterHeight}, 2.0 * X, 0.62 * Y, Z, f, pack_rgb(60, 60, 60), rng, noise);  // counter top
  add_rectangle(c, {3.0, 2.0, SyntheticRoom::kTableHeight}, 1.2 * X, 0.8 * Y, Z, f, pack_rgb(150, 100, 60), rng, noise);  // table
  // A side panel facing +x with a shelf board sticking out of it (not a handle).
  add_rectangle(c, {4.0, 3.0, 0.2}, 0.8 * Y, 1.0 * Z, X, f, wall, rng, noise);
  add_rectangle(c, {4.0, 3.1, 0.8}, 0.3 * X, 0.5 * Y, Z, f, wall, rng, noise);
  for (const auto& centre : room.handle_centre)  // 20 cm bars, 1.5 cm thick, 4 cm in front
    for (double x = -0.1; x <= 0.1001; x += 0.01)
      for (double dz : {-0.005, 0.005}) {
        c.points.push_back((centre + Eigen::Vector3d(x, rng.normal(0, noise), dz)).cast<float>());
        c.normals.push_back(Y.cast<float>());
        c.rgb.push_back(dark);
      }
  for (double dx = -0.02; dx <= 0.0201; dx += 0.01)
    for (double dz = -0.02; dz <= 0.0201; dz += 0.01)
      if (dx * dx + dz * dz <= 0.02 * 0.02 + 1e-9) {
        c.points.push_back((room.knob_centre + Eigen::Vector3d(dx, rng.normal(0, noise), dz)).cast<float>());
        c.normals.push_back(Y.cast<float>());
        c.rgb.push_back(dark);
      }
  room.world_from_room = Eigen::AngleAxisd(yaw, Z) * Eigen::Translation3d(0.3, -0.2, 0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.points[i] = (room.world_from_room * c.points[i].cast<double>()).cast<float>();
    c.normals[i] = (room.world_from_room.linear() * c.normals[i].cast<double>()).cast<float>();
  }
  c.width = std::uint32_t(c.size());
  return room;
}

// The room with both fronts red: one colour region over the two.
inline SyntheticRoom one_colour_room() {
  SyntheticRoom room = synthetic_room();
  for (auto& rgb : room.cloud.rgb)
    if (rgb == pack_rgb(40, 60, 170)) rgb = pack_rgb(190, 50, 40);
  return room;
}

}  // namespace semap::testing
