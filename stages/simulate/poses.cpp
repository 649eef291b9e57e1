#include "poses.hpp"

#include <cmath>
#include <limits>

#include "semap/common/random.hpp"

namespace semap::simulate {

Eigen::Isometry3d to_isometry(const Pose2& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(pose.x, pose.y, 0);
  t.linear() = Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

FloorGrid floor_grid(const Scene& scene, double resolution, double robot_height) {
  const auto poses = scene.world_from_link();
  Eigen::AlignedBox3d floor_area;
  std::vector<Eigen::AlignedBox3d> obstacles;
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    for (const auto& v : scene.links[l].visuals) {
      const auto local = visual_bounds(v);
      Eigen::AlignedBox3d world;
      for (int c = 0; c < 8; ++c) world.extend(poses[l] * local.corner(Eigen::AlignedBox3d::CornerType(c)));
      floor_area.extend(world);
      if (world.max().z() > 0.05 && world.min().z() < robot_height) obstacles.push_back(world);
    }
  }
  FloorGrid grid;
  grid.resolution = resolution;
  grid.origin = floor_area.min().head<2>();
  grid.nx = std::max(1, int(std::ceil(floor_area.sizes().x() / resolution)));
  grid.ny = std::max(1, int(std::ceil(floor_area.sizes().y() / resolution)));
  grid.blocked.assign(std::size_t(grid.nx) * grid.ny, 0);
  for (const auto& box : obstacles) {
    const int x0 = int(std::floor((box.min().x() - grid.origin.x()) / resolution));
    const int x1 = int(std::ceil((box.max().x() - grid.origin.x()) / resolution));
    const int y0 = int(std::floor((box.min().y() - grid.origin.y()) / resolution));
    const int y1 = int(std::ceil((box.max().y() - grid.origin.y()) / resolution));
    for (int iy = std::max(0, y0); iy < std::min(grid.ny, y1); ++iy)
      for (int ix = std::max(0, x0); ix < std::min(grid.nx, x1); ++ix) grid.blocked[std::size_t(iy) * grid.nx + ix] = 1;
  }
  return grid;
}

std::vector<Pose2> choose_scan_poses(const Scene& scene, int count, double clearance, std::uint64_t seed) {
  const FloorGrid grid = floor_grid(scene, 0.1);
  const int r = int(std::ceil(clearance / grid.resolution));
  std::vector<Eigen::Vector2d> candidates;
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int ix = 0; ix < grid.nx; ++ix) {
      bool free = true;
      for (int dy = -r; dy <= r && free; ++dy)
        for (int dx = -r; dx <= r && free; ++dx)
          if (dx * dx + dy * dy <= r * r && grid.is_blocked(ix + dx, iy + dy)) free = false;
      if (free) candidates.push_back(grid.origin + grid.resolution * Eigen::Vector2d(ix + 0.5, iy + 0.5));
    }
  std::vector<Pose2> poses;
  if (candidates.empty() || count <= 0) return poses;
  Rng rng(seed);
  std::vector<double> nearest(candidates.size(), std::numeric_limits<double>::infinity());
  std::size_t next = rng.below(candidates.size());
  while (int(poses.size()) < count) {
    poses.push_back({candidates[next].x(), candidates[next].y(), rng.uniform(-M_PI, M_PI)});
    std::size_t best = 0;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      nearest[i] = std::min(nearest[i], (candidates[i] - candidates[next]).norm());
      if (nearest[i] > nearest[best]) best = i;
    }
    if (nearest[best] <= 0) break;  // every free cell is taken
    next = best;
  }
  return poses;
}

}  // namespace semap::simulate
