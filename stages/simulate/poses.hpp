#pragma once
// Where the robot stands: scan poses spread over the free floor, and the navigation grid they
// are chosen on (cells blocked by anything between the floor and the robot's height).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "scene.hpp"

namespace semap::simulate {

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

// The navigation grid's cell: 5 cm, so that a clearance holds to within 2.5 cm and a PR2 fits in the
// 0.95 m aisles of a real flat (10 cm cells closed them, and half the fronts had nowhere to stand).
inline constexpr double kFloorCell = 0.05;

struct FloorGrid {
  double resolution = kFloorCell;
  Eigen::Vector2d origin;  // world x, y of cell (0, 0)'s corner
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> blocked;  // row-major, y rows
  bool is_blocked(int ix, int iy) const { return ix < 0 || iy < 0 || ix >= nx || iy >= ny || blocked[std::size_t(iy) * nx + ix]; }
  // The row-major index of the cell holding world point `p`, or -1 outside the grid.
  std::ptrdiff_t cell_at(const Eigen::Vector2d& p) const {
    const double fx = std::floor((p.x() - origin.x()) / resolution), fy = std::floor((p.y() - origin.y()) / resolution);
    if (!(fx >= 0 && fy >= 0 && fx < nx && fy < ny)) return -1;
    return std::ptrdiff_t(fy) * nx + std::ptrdiff_t(fx);
  }
  // Whether `mask` (one flag per cell) holds at world point `p`; false outside the grid.
  bool holds(const std::vector<std::uint8_t>& mask, const Eigen::Vector2d& p) const {
    const std::ptrdiff_t cell = cell_at(p);
    return cell >= 0 && mask[std::size_t(cell)] != 0;
  }
};

// Blocked cells: any geometry overlapping heights [0.05, robot_height] m.
FloorGrid floor_grid(const Scene& scene, double resolution = kFloorCell, double robot_height = 1.9);

// Cells whose centre is at least `clearance` from every blocked cell (where the robot fits).
std::vector<std::uint8_t> clearance_mask(const FloorGrid& grid, double clearance);

// The cells of `mask` the robot can drive to from `from` (8-connected), as a mask of the grid.
std::vector<std::uint8_t> reachable_from(const FloorGrid& grid, const std::vector<std::uint8_t>& mask,
                                         const Eigen::Vector2d& from);

// A collision-free path over the cells of `mask` (8-connected, shortest), as world points from
// `from` to `to`, shortened where a straight line stays inside the mask; empty if none.
std::vector<Eigen::Vector2d> plan_path(const FloorGrid& grid, const std::vector<std::uint8_t>& mask, const Eigen::Vector2d& from,
                                       const Eigen::Vector2d& to);

// `count` poses at least `clearance` from anything blocked, all reachable from each other, spread by farthest-point sampling
// from a seeded start and then ordered as a nearest-neighbour tour; yaw random. Fewer when the floor has fewer free cells.
std::vector<Pose2> choose_scan_poses(const Scene& scene, int count, double clearance, std::uint64_t seed);

Eigen::Isometry3d to_isometry(const Pose2& pose);

}  // namespace semap::simulate
