#include "poses.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "box_grid.hpp"
#include "semap/common/geometry.hpp"
#include "semap/common/log.hpp"
#include "semap/common/random.hpp"

namespace semap::simulate {

Eigen::Isometry3d to_isometry(const Pose2& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(pose.x, pose.y, 0);
  t.linear() = Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

namespace {

// A box blocks the cells its footprint touches: the outline of its corners seen from above, not
// its bounding box in the world's axes (a wall of a model turned 30 degrees would block the
// room it stands around). A box along the world's axes blocks the cells its world box overlaps.
void block_box(FloorGrid& grid, const Eigen::AlignedBox3d& world, const Eigen::AlignedBox3d& local,
               const Eigen::Isometry3d& world_from_local) {
  std::vector<Eigen::Vector2d> corners;
  for (int c = 0; c < 8; ++c)
    corners.push_back((world_from_local * local.corner(Eigen::AlignedBox3d::CornerType(c))).head<2>());
  const std::vector<Eigen::Vector2d> footprint = convex_hull(corners);
  // Along the axes when every side of its footprint is within half a degree of one (as model_yaw
  // takes a model): the IAS model turns its island by 3.141 rad, 0.03 degrees off a half turn.
  bool along_axes = true;
  for (std::size_t k = 0; k < footprint.size() && along_axes; ++k) {
    const Eigen::Vector2d side = (footprint[(k + 1) % footprint.size()] - footprint[k]).cwiseAbs();
    along_axes = side.norm() < 1e-6 || std::atan2(side.minCoeff(), side.maxCoeff()) <= kAlongAxesRad;
  }
  const double resolution = grid.resolution;
  const int x0 = int(std::floor((world.min().x() - grid.origin.x()) / resolution));
  const int x1 = int(std::ceil((world.max().x() - grid.origin.x()) / resolution));
  const int y0 = int(std::floor((world.min().y() - grid.origin.y()) / resolution));
  const int y1 = int(std::ceil((world.max().y() - grid.origin.y()) / resolution));
  for (int iy = std::max(0, y0); iy < std::min(grid.ny, y1); ++iy)
    for (int ix = std::max(0, x0); ix < std::min(grid.nx, x1); ++ix) {
      const Eigen::Vector2d centre = grid.origin + resolution * Eigen::Vector2d(ix + 0.5, iy + 0.5);
      // A turned footprint blocks the cells whose centre is within half a cell of each of its sides.
      if (along_axes || footprint.size() < 3 || inside_convex(footprint, centre, resolution / 2))
        grid.blocked[std::size_t(iy) * grid.nx + ix] = 1;
    }
}

// A mesh blocks the cells its triangles cover from above, not its bounding box: one mesh of a
// whole flat's walls would otherwise block every room inside them.
void block_mesh_triangles(FloorGrid& grid, const Visual& visual, const Eigen::Isometry3d& world_from_visual,
                          double robot_height) {
  const double step = grid.resolution / 4;
  for (const auto& t : visual.triangles) {
    const Eigen::Vector3d a = world_from_visual * visual.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = world_from_visual * visual.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = world_from_visual * visual.vertices[t[2]].cast<double>();
    if (std::max({a.z(), b.z(), c.z()}) <= 0.05 || std::min({a.z(), b.z(), c.z()}) >= robot_height) continue;
    const double longest = std::max({(b - a).head<2>().norm(), (c - a).head<2>().norm(), (c - b).head<2>().norm()});
    const int n = std::max(1, int(std::ceil(longest / step)));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector2d p = (a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n)).head<2>();
        if (const std::ptrdiff_t cell = grid.cell_at(p); cell >= 0) grid.blocked[std::size_t(cell)] = 1;
      }
  }
}

}  // namespace

FloorGrid floor_grid(const Scene& scene, double resolution, double robot_height) {
  const auto poses = scene.world_from_link();
  Eigen::AlignedBox3d floor_area;
  struct Obstacle {
    Eigen::AlignedBox3d world, local;
    Eigen::Isometry3d world_from_local;
  };
  std::vector<Obstacle> obstacles;
  std::vector<std::pair<const Visual*, Eigen::Isometry3d>> meshes;
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    for (const auto& v : scene.links[l].visuals) {
      const Eigen::AlignedBox3d world = transformed_box(visual_bounds(v), poses[l]);
      floor_area.extend(world);
      if (!(world.max().z() > 0.05 && world.min().z() < robot_height)) continue;
      if (v.shape == Shape::Mesh)
        meshes.emplace_back(&v, poses[l] * v.link_from_visual);
      else
        obstacles.push_back({world, primitive_extent(v), poses[l] * v.link_from_visual});
    }
  }
  FloorGrid grid;
  grid.resolution = resolution;
  grid.origin = floor_area.min().head<2>();
  grid.nx = std::max(1, int(std::ceil(floor_area.sizes().x() / resolution)));
  grid.ny = std::max(1, int(std::ceil(floor_area.sizes().y() / resolution)));
  grid.blocked.assign(std::size_t(grid.nx) * grid.ny, 0);
  for (const auto& o : obstacles) block_box(grid, o.world, o.local, o.world_from_local);
  for (const auto& [visual, pose] : meshes) block_mesh_triangles(grid, *visual, pose, robot_height);
  return grid;
}

std::vector<std::uint8_t> clearance_mask(const FloorGrid& grid, double clearance) {
  const int r = int(std::ceil(clearance / grid.resolution));
  std::vector<std::uint8_t> mask(grid.blocked.size(), 0);
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int ix = 0; ix < grid.nx; ++ix) {
      bool free = true;
      for (int dy = -r; dy <= r && free; ++dy)
        for (int dx = -r; dx <= r && free; ++dx)
          if (dx * dx + dy * dy <= r * r && grid.is_blocked(ix + dx, iy + dy)) free = false;
      mask[std::size_t(iy) * grid.nx + ix] = free;
    }
  return mask;
}

namespace {

int cell_of(const FloorGrid& grid, const Eigen::Vector2d& p) {
  const int ix = std::clamp(int((p.x() - grid.origin.x()) / grid.resolution), 0, grid.nx - 1);
  const int iy = std::clamp(int((p.y() - grid.origin.y()) / grid.resolution), 0, grid.ny - 1);
  return iy * grid.nx + ix;
}

Eigen::Vector2d centre_of(const FloorGrid& grid, int cell) {
  return grid.origin + grid.resolution * Eigen::Vector2d(cell % grid.nx + 0.5, cell / grid.nx + 0.5);
}

bool line_inside(const FloorGrid& grid, const std::vector<std::uint8_t>& mask, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const int steps = std::max(1, int(std::ceil((b - a).norm() / (grid.resolution / 2))));
  for (int k = 0; k <= steps; ++k)
    if (!mask[std::size_t(cell_of(grid, a + (b - a) * double(k) / steps))]) return false;
  return true;
}

// Dijkstra over 8-connected cells of the mask; the predecessor of each reached cell.
std::vector<int> shortest_paths(const FloorGrid& grid, const std::vector<std::uint8_t>& mask, int start) {
  std::vector<double> cost(mask.size(), std::numeric_limits<double>::infinity());
  std::vector<int> previous(mask.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  cost[start] = 0;
  open.push({0, start});
  while (!open.empty()) {
    const auto [c, cell] = open.top();
    open.pop();
    if (c > cost[cell]) continue;
    const int x = cell % grid.nx, y = cell / grid.nx;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= grid.nx || ny >= grid.ny) continue;
        const int next = ny * grid.nx + nx;
        if (!mask[next]) continue;
        const double step = (dx && dy) ? M_SQRT2 : 1.0;
        if (c + step < cost[next]) {
          cost[next] = c + step;
          previous[next] = cell;
          open.push({cost[next], next});
        }
      }
  }
  return previous;
}

// Marks with `label` every cell of `mask` 8-connected to `start` that `area` has unmarked (-1);
// how many it marked.
std::size_t flood(const FloorGrid& grid, const std::vector<std::uint8_t>& mask, int start, int label,
                  std::vector<int>& area) {
  std::vector<int> stack = {start};
  area[std::size_t(start)] = label;
  std::size_t size = 0;
  while (!stack.empty()) {
    const int cell = stack.back();
    stack.pop_back();
    ++size;
    const int x = cell % grid.nx, y = cell / grid.nx;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= grid.nx || ny >= grid.ny) continue;
        const int next = ny * grid.nx + nx;
        if (mask[std::size_t(next)] && area[std::size_t(next)] < 0)
          area[std::size_t(next)] = label, stack.push_back(next);
      }
  }
  return size;
}

// A cell of the largest 8-connected area of free cells (ties: the area whose first cell comes first).
int largest_free_area_cell(const FloorGrid& grid, const std::vector<std::uint8_t>& mask,
                           const std::vector<int>& free_cells) {
  std::vector<int> area(mask.size(), -1);
  int best = free_cells.front();
  std::size_t best_size = 0;
  for (int seed : free_cells) {
    if (area[std::size_t(seed)] >= 0) continue;
    const std::size_t size = flood(grid, mask, seed, seed, area);
    if (size > best_size) best_size = size, best = seed;
  }
  return best;
}

}  // namespace

std::vector<std::uint8_t> reachable_from(const FloorGrid& grid, const std::vector<std::uint8_t>& mask,
                                         const Eigen::Vector2d& from) {
  std::vector<std::uint8_t> reached(mask.size(), 0);
  const int start = cell_of(grid, from);
  if (!mask[std::size_t(start)]) return reached;
  std::vector<int> area(mask.size(), -1);
  flood(grid, mask, start, 0, area);
  for (std::size_t i = 0; i < area.size(); ++i) reached[i] = area[i] == 0;
  return reached;
}

std::vector<Eigen::Vector2d> plan_path(const FloorGrid& grid, const std::vector<std::uint8_t>& mask, const Eigen::Vector2d& from,
                                       const Eigen::Vector2d& to) {
  const int start = cell_of(grid, from), goal = cell_of(grid, to);
  if (!mask[start] || !mask[goal]) return {};
  const auto previous = shortest_paths(grid, mask, start);
  if (goal != start && previous[goal] < 0) return {};
  std::vector<Eigen::Vector2d> cells;
  for (int c = goal; c != start; c = previous[c]) cells.push_back(centre_of(grid, c));
  std::reverse(cells.begin(), cells.end());
  // Shortcut: from each kept point, jump to the farthest point still in straight sight.
  std::vector<Eigen::Vector2d> path = {from};
  cells.push_back(to);
  std::size_t i = 0;
  while (i < cells.size()) {
    std::size_t j = cells.size() - 1;
    while (j > i && !line_inside(grid, mask, path.back(), cells[j])) --j;
    path.push_back(cells[j]);
    i = j + 1;
  }
  return path;
}

std::vector<Pose2> choose_scan_poses(const Scene& scene, int count, double clearance, std::uint64_t seed) {
  const FloorGrid grid = floor_grid(scene);
  const auto mask = clearance_mask(grid, clearance);
  std::vector<int> free_cells;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) free_cells.push_back(int(i));
  std::vector<Pose2> poses;
  if (free_cells.empty() || count <= 0) return poses;
  Rng rng(seed);
  // Only cells reachable from the first pose, so the robot can drive between all of them; the
  // first is in the largest free area (a flat's rooms, not the strip outside its walls).
  int first = free_cells[rng.below(free_cells.size())];
  auto previous = shortest_paths(grid, mask, first);
  std::size_t reached = 0;
  for (int cell : free_cells) reached += cell == first || previous[cell] >= 0;
  if (2 * reached < free_cells.size()) {
    const int largest = largest_free_area_cell(grid, mask, free_cells);
    if (largest != first) first = largest, previous = shortest_paths(grid, mask, first);
    log().info("scan poses: the seed's first cell reaches {} of {} free cells; starting in the largest free area",
               reached, free_cells.size());
  }
  std::vector<Eigen::Vector2d> candidates;
  std::size_t next = 0;
  for (int cell : free_cells) {
    if (cell != first && previous[cell] < 0) continue;
    if (cell == first) next = candidates.size();
    candidates.push_back(centre_of(grid, cell));
  }
  std::vector<double> nearest(candidates.size(), std::numeric_limits<double>::infinity());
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
  // Visit them as a robot would: each next pose the nearest one not yet scanned, so that
  // consecutive scans overlap and the drive between them is short.
  std::vector<Pose2> tour = {poses.front()};
  std::vector<bool> used(poses.size(), false);
  used[0] = true;
  while (tour.size() < poses.size()) {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const double d = std::hypot(poses[i].x - tour.back().x, poses[i].y - tour.back().y);
      if (!used[i] && d < best_d) {
        best_d = d;
        best = i;
      }
    }
    used[best] = true;
    tour.push_back(poses[best]);
  }
  return tour;
}

}  // namespace semap::simulate
