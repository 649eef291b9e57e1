#pragma once
// Where the robot stands: scan poses spread over the free floor, and the navigation grid they
// are chosen on (cells blocked by anything between the floor and the robot's height).
#include <cstdint>
#include <vector>

#include "scene.hpp"

namespace semap::simulate {

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

struct FloorGrid {
  double resolution = 0.1;
  Eigen::Vector2d origin;  // world x, y of cell (0, 0)'s corner
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> blocked;  // row-major, y rows
  bool is_blocked(int ix, int iy) const { return ix < 0 || iy < 0 || ix >= nx || iy >= ny || blocked[std::size_t(iy) * nx + ix]; }
};

// Blocked cells: any geometry overlapping heights [0.05, robot_height] m.
FloorGrid floor_grid(const Scene& scene, double resolution, double robot_height = 1.9);

// `count` poses at least `clearance` from anything blocked, spread by farthest-point sampling
// from a seeded start; yaw random. Fewer when the floor has fewer free cells.
std::vector<Pose2> choose_scan_poses(const Scene& scene, int count, double clearance, std::uint64_t seed);

Eigen::Isometry3d to_isometry(const Pose2& pose);

}  // namespace semap::simulate
