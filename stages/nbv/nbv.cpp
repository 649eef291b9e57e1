#include "nbv.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "occupancy.hpp"
#include "semap/common/memory.hpp"
#include "semap/common/random.hpp"

namespace semap::nbv {
namespace {

// Voxels per costmap cell, summed over the column: the stencil is applied per cell once.
std::vector<float> column_counts(const Costmaps& m, const std::vector<Eigen::Vector3d>& points) {
  std::vector<float> counts(std::size_t(m.nx) * std::size_t(m.ny), 0.0f);
  for (const auto& p : points) {
    const int x = int(std::floor((p.x() - m.origin_x) / m.cell)), y = int(std::floor((p.y() - m.origin_y) / m.cell));
    if (x >= 0 && y >= 0 && x < m.nx && y < m.ny) counts[std::size_t(y) * std::size_t(m.nx) + std::size_t(x)] += 1.0f;
  }
  return counts;
}

// Adds the kernel stencil, weighted by `counts`, into `out` ([orientation][y][x]).
void apply_stencil(const Costmaps& m, const std::vector<float>& counts, const Params& p, std::vector<float>& out) {
  const int reach = int(std::ceil(p.max_distance / m.cell));
  tbb::parallel_for(0, m.orientations, [&](int k) {
    const double heading = 2 * M_PI * k / m.orientations;
    // The stencil of this heading once, then added at every cell with voxels.
    std::vector<float> stencil(std::size_t(2 * reach + 1) * std::size_t(2 * reach + 1));
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx)
        stencil[std::size_t(dy + reach) * std::size_t(2 * reach + 1) + std::size_t(dx + reach)] = float(kernel(dx * m.cell, dy * m.cell, heading, p));
    for (int ty = 0; ty < m.ny; ++ty)
      for (int tx = 0; tx < m.nx; ++tx) {
        const float c = counts[std::size_t(ty) * std::size_t(m.nx) + std::size_t(tx)];
        if (c == 0.0f) continue;
        for (int dy = -reach; dy <= reach; ++dy) {
          const int y = ty + dy;
          if (y < 0 || y >= m.ny) continue;
          for (int dx = -reach; dx <= reach; ++dx) {
            const int x = tx + dx;
            if (x < 0 || x >= m.nx) continue;
            const float w = stencil[std::size_t(dy + reach) * std::size_t(2 * reach + 1) + std::size_t(dx + reach)];
            if (w != 0.0f) out[m.at(k, y, x)] += c * w;
          }
        }
      }
  });
}

std::uint32_t heat(double t) {  // 0..1 to a colour-blind-safe ramp (dark blue to yellow)
  t = std::clamp(t, 0.0, 1.0);
  const int r = int(255 * std::min(1.0, 1.6 * t)), g = int(255 * std::sqrt(t)), b = int(255 * (1 - t) * 0.6 + 40 * t);
  return std::uint32_t(r) << 16 | std::uint32_t(g) << 8 | std::uint32_t(std::min(255, b));
}

}  // namespace

double kernel(double dx, double dy, double heading, const Params& p) {
  const double d = std::hypot(dx, dy);
  if (d < p.min_distance || d > p.max_distance) return 0.0;
  // The target is at -(dx, dy) from the robot: its bearing against the heading.
  double bearing = std::atan2(-dy, -dx) - heading;
  bearing = std::remainder(bearing, 2 * M_PI);
  if (std::abs(bearing) > p.fov_deg * M_PI / 360) return 0.0;
  const bool inner = d >= p.inner_min && d <= p.inner_max && std::abs(bearing) <= p.inner_angle_deg * M_PI / 180;
  return inner ? 2.0 : 1.0;
}

Costmaps costmaps(const octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& fringe, const Params& p) {
  Costmaps m;
  m.orientations = p.orientations;
  m.cell = p.cell;
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  m.origin_x = std::floor(x0 / p.cell) * p.cell;
  m.origin_y = std::floor(y0 / p.cell) * p.cell;
  m.nx = std::max(1, int(std::ceil((x1 - m.origin_x) / p.cell)));
  m.ny = std::max(1, int(std::ceil((y1 - m.origin_y) / p.cell)));
  const std::size_t cells = std::size_t(m.nx) * std::size_t(m.ny);
  // The three float stacks and the byte maps, before any is allocated.
  require_memory(std::uint64_t(cells) * (3 * sizeof(float) * std::uint64_t(m.orientations) + 4), "nbv.cell",
                 "costmaps of " + std::to_string(m.orientations) + " x " + std::to_string(m.ny) + " x " + std::to_string(m.nx) + " cells",
                 "a larger cell or fewer orientations need less");
  // Occupied voxels (every one at the finest resolution), obstacles for the base and the floor.
  std::vector<Eigen::Vector3d> occupied;
  std::vector<std::uint8_t> blocked(cells, 0), floor(cells, 0);
  auto cell_of = [&](double x, double y) {
    const int cx = int(std::floor((x - m.origin_x) / p.cell)), cy = int(std::floor((y - m.origin_y) / p.cell));
    return cx >= 0 && cy >= 0 && cx < m.nx && cy < m.ny ? std::ptrdiff_t(cy) * m.nx + cx : std::ptrdiff_t(-1);
  };
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const int n = std::max(1, int(std::lround(size / res)));
    const octomap::point3d c = it.getCoordinate();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int l = 0; l < n; ++l) {
          const Eigen::Vector3d v(c.x() - size / 2 + (i + 0.5) * res, c.y() - size / 2 + (j + 0.5) * res, c.z() - size / 2 + (l + 0.5) * res);
          occupied.push_back(v);
          const auto cell = cell_of(v.x(), v.y());
          if (cell < 0) continue;
          if (std::abs(v.z()) <= std::max(0.1, res)) floor[std::size_t(cell)] = 1;
          else if (v.z() > 0.1 && v.z() <= p.robot_height) blocked[std::size_t(cell)] = 1;
        }
  }
  // The navigation map: blocked cells dilated by the robot's radius; a cell is navigable when
  // its floor was seen and nothing is within the radius.
  m.navigable.assign(cells, 0);
  const int r = int(std::ceil(p.robot_radius / p.cell));
  for (int y = 0; y < m.ny; ++y)
    for (int x = 0; x < m.nx; ++x) {
      if (!floor[std::size_t(y) * std::size_t(m.nx) + std::size_t(x)]) continue;
      bool free = true;
      for (int dy = -r; dy <= r && free; ++dy)
        for (int dx = -r; dx <= r && free; ++dx) {
          const int yy = y + dy, xx = x + dx;
          if (dx * dx + dy * dy > r * r || yy < 0 || xx < 0 || yy >= m.ny || xx >= m.nx) continue;
          free = !blocked[std::size_t(yy) * std::size_t(m.nx) + std::size_t(xx)];
        }
      m.navigable[std::size_t(y) * std::size_t(m.nx) + std::size_t(x)] = free;
    }
  m.floor_seen = std::move(floor);
  const std::size_t total = std::size_t(m.orientations) * cells;
  m.fringe.assign(total, 0.0f);
  m.occupied.assign(total, 0.0f);
  apply_stencil(m, column_counts(m, fringe), p, m.fringe);
  apply_stencil(m, column_counts(m, occupied), p, m.occupied);
  m.cost.assign(total, 0.0f);
  for (int k = 0; k < m.orientations; ++k)
    for (std::size_t c = 0; c < cells; ++c)
      if (m.navigable[c])
        m.cost[std::size_t(k) * cells + c] = p.score == "fringe" ? m.fringe[std::size_t(k) * cells + c]
                                                                 : std::min(m.fringe[std::size_t(k) * cells + c], m.occupied[std::size_t(k) * cells + c]);
  return m;
}

VoxelKeys unseen_surface(const octomap::OcTree& tree, double max_height) {
  VoxelKeys unseen;
  const double resolution = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    // A pruned leaf is a block of voxels: the voxels on the outside of its six faces.
    const int n = std::max(1, int(std::lround(it.getSize() / resolution)));
    const double low_x = it.getX() - it.getSize() / 2 + resolution / 2, low_y = it.getY() - it.getSize() / 2 + resolution / 2,
                 low_z = it.getZ() - it.getSize() / 2 + resolution / 2;
    for (int a = -1; a <= n; ++a)
      for (int b = -1; b <= n; ++b)
        for (int c = -1; c <= n; ++c) {
          const int outside = (a < 0 || a >= n) + (b < 0 || b >= n) + (c < 0 || c >= n);
          if (outside != 1) continue;  // face neighbours only
          const double z = low_z + c * resolution;
          if (z < 0 || z > max_height) continue;
          const octomap::OcTreeKey key = tree.coordToKey(low_x + a * resolution, low_y + b * resolution, z);
          if (!tree.search(key)) unseen.insert(key);
        }
  }
  // The floor goes on where it was not seen, and not only at the rim of what was: the laser sees
  // no floor nearer than its height below its lowest tilt (a disc 1.2 m in radius from 1.2 m up
  // at 45 degrees), and farther off its lines lie apart (26 cm at 2 m for 28 lines over 90
  // degrees), with free voxels between where the rays passed low. A floor column (the two layers
  // about z = 0) with no occupied voxel, unknown or free, is unseen floor: counted once, at the
  // upper layer, which a ray down to the floor crosses first.
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  const octomap::OcTreeKey low = tree.coordToKey(x0 + resolution / 2, y0 + resolution / 2, -resolution / 2),
                           high = tree.coordToKey(x1 - resolution / 2, y1 - resolution / 2, resolution / 2);
  for (unsigned kx = low[0]; kx <= high[0]; ++kx)
    for (unsigned ky = low[1]; ky <= high[1]; ++ky) {
      const octomap::OcTreeKey below(octomap::key_type(kx), octomap::key_type(ky), low[2]), above(octomap::key_type(kx), octomap::key_type(ky), high[2]);
      const auto *node_below = tree.search(below), *node_above = tree.search(above);
      if ((node_below && tree.isNodeOccupied(node_below)) || (node_above && tree.isNodeOccupied(node_above))) continue;
      unseen.insert(above);
    }
  return unseen;
}

std::vector<View> rank_views(const octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& fringe, const Costmaps& m, const Params& p,
                             std::uint64_t seed) {
  // Sampling proportional to C, without drawing an entry twice.
  std::vector<double> cumulative(m.cost.size());
  double sum = 0;
  for (std::size_t i = 0; i < m.cost.size(); ++i) cumulative[i] = sum += m.cost[i];
  std::vector<std::size_t> picked;
  const std::size_t cells = std::size_t(m.nx) * std::size_t(m.ny);
  // Fans that turn all the way round see the same from every heading: one view per cell then.
  const bool all_round = p.sweeps * p.fov_deg >= 360.0;
  auto same_view = [&](std::size_t a, std::size_t b) { return all_round ? a % cells == b % cells : a == b; };
  Rng rng(seed);
  for (int attempt = 0; sum > 0 && int(picked.size()) < p.samples && attempt < 20 * p.samples; ++attempt) {
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), rng.uniform() * sum);
    const std::size_t i = std::size_t(std::min<std::ptrdiff_t>(it - cumulative.begin(), std::ptrdiff_t(cumulative.size()) - 1));
    if (m.cost[i] > 0 && std::none_of(picked.begin(), picked.end(), [&](std::size_t j) { return same_view(i, j); })) picked.push_back(i);
  }
  VoxelKeys fringe_keys;
  for (const auto& f : fringe) fringe_keys.insert(tree.coordToKey(f.x(), f.y(), f.z()));
  const VoxelKeys unseen = p.score == "surface" ? unseen_surface(tree, p.unknown_max_height) : VoxelKeys{};
  std::vector<View> views(picked.size());
  tbb::parallel_for(std::size_t(0), picked.size(), [&](std::size_t v) {
    const std::size_t i = picked[v];
    const int k = int(i / cells), y = int((i % cells) / std::size_t(m.nx)), x = int(i % std::size_t(m.nx));
    View view;
    view.x = m.origin_x + (x + 0.5) * m.cell;
    view.y = m.origin_y + (y + 0.5) * m.cell;
    view.yaw = 2 * M_PI * k / m.orientations;
    view.reward = m.cost[i];
    // The laser model: a fan of beams, tilted over the lines; each ray stops at the first
    // occupied voxel and counts the fringe voxels it passes.
    VoxelKeys seen_fringe, seen_occupied, seen_unknown;
    const bool count_unknown = p.score == "unknown", count_surface = p.score == "surface";
    const octomap::point3d origin(float(view.x), float(view.y), float(p.laser_height));
    for (int l = 0; l < p.lines * p.sweeps; ++l) {
      const int line = l % p.lines, sweep = l / p.lines;
      const double tilt = (p.lines > 1 ? p.tilt_min_deg + (p.tilt_max_deg - p.tilt_min_deg) * line / (p.lines - 1) : 0) * M_PI / 180;
      for (int b = 0; b < p.beams; ++b) {
        const double azimuth = view.yaw + 2 * M_PI * sweep / p.sweeps + (p.beams > 1 ? -p.fov_deg / 2 + p.fov_deg * b / (p.beams - 1) : 0) * M_PI / 180;
        const octomap::point3d end(origin + octomap::point3d(float(std::cos(tilt) * std::cos(azimuth)), float(std::cos(tilt) * std::sin(azimuth)),
                                                             float(std::sin(tilt))) * float(p.max_range));
        bool stopped = false;
        octree::trace_ray(tree, origin, end, [&](const octomap::OcTreeKey& key) {
          if (stopped) return;
          if (fringe_keys.count(key)) seen_fringe.insert(key);
          const auto* node = tree.search(key);
          if (node && tree.isNodeOccupied(node)) seen_occupied.insert(key), stopped = true;
          if (!node && count_unknown) {
            const double z = tree.keyToCoord(key[2]);
            if (z >= 0 && z <= p.unknown_max_height) seen_unknown.insert(key);
          }
          if (count_surface && unseen.count(key)) seen_unknown.insert(key);
        });
      }
    }
    view.fringe_seen = int(seen_fringe.size());
    view.occupied_seen = int(seen_occupied.size());
    view.unknown_seen = int(seen_unknown.size());
    // The entropy of what the view sees: new (fringe, or the unknown counted) against known surface.
    const double fresh = count_unknown || count_surface ? double(view.unknown_seen) : double(view.fringe_seen), n = fresh + double(view.occupied_seen);
    for (double c : {fresh, double(view.occupied_seen)})
      if (c > 0) view.entropy -= (c / n) * std::log(c / n);
    view.score = p.score == "fringe"    ? double(view.fringe_seen)
                 : p.score == "visible" ? std::min(view.fringe_seen, view.occupied_seen) * view.entropy
                 : count_unknown || count_surface ? view.unknown_seen * view.entropy
                                        : view.reward * view.entropy;
    views[v] = view;
  });
  std::stable_sort(views.begin(), views.end(), [](const View& a, const View& b) { return a.score > b.score; });
  return views;
}

Image costmap_picture(const Costmaps& m) {
  const int scale = std::max(1, 200 / std::max(m.nx, m.ny)), w = m.nx * scale, h = m.ny * scale, columns = 4;
  const int rows = (m.orientations + columns - 1) / columns;
  Image image = blank_image(columns * (w + 10), rows * (h + 10));
  float top = 0;
  for (float c : m.cost) top = std::max(top, c);
  for (int k = 0; k < m.orientations; ++k) {
    const int ox = (k % columns) * (w + 10) + 5, oy = (k / columns) * (h + 10) + 5;
    for (int y = 0; y < m.ny; ++y)
      for (int x = 0; x < m.nx; ++x) {
        const float c = m.cost[m.at(k, y, x)];
        const std::uint32_t rgb = !m.navigable[std::size_t(y) * std::size_t(m.nx) + std::size_t(x)] ? 0xD0D0D0u : heat(top > 0 ? c / top : 0);
        draw_dot(image, ox + x * scale + scale / 2.0, oy + (m.ny - 1 - y) * scale + scale / 2.0, scale, rgb);
      }
    // The heading of this panel, as an arrow in its corner.
    const double a = 2 * M_PI * k / m.orientations;
    draw_line(image, ox + 12, oy + 12, ox + 12 + 10 * std::cos(a), oy + 12 - 10 * std::sin(a), 0x000000u, 2);
  }
  return image;
}

Image views_picture(const octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& fringe, const Costmaps& m, const std::vector<View>& views) {
  const int scale = std::max(2, 600 / std::max(m.nx, m.ny));
  Image image = blank_image(m.nx * scale, m.ny * scale);
  auto px = [&](double x, double y) { return Eigen::Vector2d((x - m.origin_x) / m.cell * scale, (m.ny - (y - m.origin_y) / m.cell) * scale); };
  for (int y = 0; y < m.ny; ++y)
    for (int x = 0; x < m.nx; ++x)
      if (m.navigable[std::size_t(y) * std::size_t(m.nx) + std::size_t(x)])
        draw_dot(image, (x + 0.5) * scale, (m.ny - y - 0.5) * scale, scale, 0xE8F0E8u);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    if (tree.isNodeOccupied(*it) && it.getZ() > 0.1 && it.getZ() < 2.0) {  // furniture and walls, not floor or ceiling
      const auto q = px(it.getX(), it.getY());
      draw_dot(image, q.x(), q.y(), 2, 0x404040u);
    }
  for (const auto& f : fringe) {
    const auto q = px(f.x(), f.y());
    draw_dot(image, q.x(), q.y(), 3, 0xD55E00u);  // vermilion
  }
  for (std::size_t i = views.size(); i-- > 0;) {
    const auto& v = views[i];
    const auto q = px(v.x, v.y);
    const std::uint32_t rgb = i == 0 ? 0x0072B2u : i < 10 ? 0x56B4E9u : 0xB0B0B0u;  // best blue, top ten sky blue
    draw_circle(image, q.x(), q.y(), i == 0 ? 6 : 3, rgb, 2);
    draw_line(image, q.x(), q.y(), q.x() + 14 * std::cos(v.yaw), q.y() - 14 * std::sin(v.yaw), rgb, i == 0 ? 3 : 1);
  }
  return image;
}

}  // namespace semap::nbv
