#include "coverage.hpp"

#include <tbb/parallel_for.h>

#include <cmath>
#include <deque>

#include "semap/common/kdtree.hpp"
#include "semap/common/random.hpp"

namespace semap::explore {

std::vector<std::uint8_t> reachable_cells(const simulate::FloorGrid& grid, const std::vector<std::uint8_t>& mask, const Eigen::Vector2d& start) {
  std::vector<std::uint8_t> reached(mask.size(), 0);
  const int sx = int(std::floor((start.x() - grid.origin.x()) / grid.resolution)), sy = int(std::floor((start.y() - grid.origin.y()) / grid.resolution));
  if (sx < 0 || sy < 0 || sx >= grid.nx || sy >= grid.ny || !mask[std::size_t(sy) * std::size_t(grid.nx) + std::size_t(sx)]) return reached;
  std::deque<std::pair<int, int>> queue{{sx, sy}};
  reached[std::size_t(sy) * std::size_t(grid.nx) + std::size_t(sx)] = 1;
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= grid.nx || yy >= grid.ny) continue;
        const std::size_t c = std::size_t(yy) * std::size_t(grid.nx) + std::size_t(xx);
        if (!mask[c] || reached[c]) continue;
        reached[c] = 1;
        queue.emplace_back(xx, yy);
      }
  }
  return reached;
}

SurfaceSamples sample_surfaces(const simulate::Scene& scene, const simulate::RayCaster& caster, const simulate::LaserParams& laser,
                               const simulate::FloorGrid& grid, const std::vector<std::uint8_t>& reachable, const CoverageParams& params,
                               std::uint64_t seed) {
  SurfaceSamples s;
  const auto soup = simulate::tessellate(scene);
  Rng rng(seed);
  const double per_sample = params.spacing * params.spacing;
  for (const auto& t : soup.triangles) {
    const Eigen::Vector3f a = soup.vertices[std::size_t(t[0])], b = soup.vertices[std::size_t(t[1])], c = soup.vertices[std::size_t(t[2])];
    const Eigen::Vector3f cross = (b - a).cross(c - a);
    const double area = 0.5 * double(cross.norm());
    if (area <= 0) continue;
    s.area += area;
    // Stochastic rounding keeps the expected samples per area exact for small triangles.
    const double expected = area / per_sample;
    const int n = int(expected) + (rng.uniform() < expected - std::floor(expected) ? 1 : 0);
    const Eigen::Vector3f normal = cross.normalized();
    for (int i = 0; i < n; ++i) {
      double u = rng.uniform(), v = rng.uniform();
      if (u + v > 1) u = 1 - u, v = 1 - v;
      s.points.push_back(a + float(u) * (b - a) + float(v) * (c - a));
      s.normals.push_back(normal);
    }
  }
  // Standpoints every view_spacing over the cells the robot can reach, the laser at its height.
  std::vector<Eigen::Vector3f> origins;
  const int step = std::max(1, int(std::lround(params.view_spacing / grid.resolution)));
  for (int y = step / 2; y < grid.ny; y += step)
    for (int x = step / 2; x < grid.nx; x += step)
      if (reachable[std::size_t(y) * std::size_t(grid.nx) + std::size_t(x)])
        origins.emplace_back(float(grid.origin.x() + (x + 0.5) * grid.resolution), float(grid.origin.y() + (y + 0.5) * grid.resolution),
                             float(laser.mount.z()));
  const double sin_min = std::sin(laser.tilt_min_deg * M_PI / 180), sin_max = std::sin(laser.tilt_max_deg * M_PI / 180);
  const double cos_grazing = std::cos(params.max_incidence_deg * M_PI / 180);
  s.observable.assign(s.points.size(), 0);
  tbb::parallel_for(std::size_t(0), s.points.size(), [&](std::size_t i) {
    for (const auto& o : origins) {
      const Eigen::Vector3f d = s.points[i] - o;
      const float range = d.norm();
      if (range < laser.min_range || range > laser.max_range) continue;
      const Eigen::Vector3f dir = d / range;
      if (dir.z() < sin_min || dir.z() > sin_max || std::abs(double(dir.dot(s.normals[i]))) < cos_grazing) continue;
      simulate::Hit hit;
      // The patch is seen if the first surface along the ray is the patch's own.
      if (!caster.cast(o, dir, 0.0f, range + 0.01f, hit) || hit.distance >= range - 0.01f) {
        s.observable[i] = 1;
        return;
      }
    }
  });
  for (std::size_t i = 0; i < s.points.size(); ++i)
    if (s.observable[i]) ++s.observable_count, s.observable_in_band += s.points[i].z() <= params.max_height;
  return s;
}

Coverage coverage(const SurfaceSamples& samples, const std::vector<Eigen::Vector3f>& world_points, const CoverageParams& params) {
  if (samples.observable_count == 0 || world_points.empty()) return {};
  const KdTree tree(world_points);
  const float reach = float(params.spacing / std::sqrt(2.0) + params.distance);
  std::vector<std::uint8_t> observed(samples.points.size(), 0);
  tbb::parallel_for(std::size_t(0), samples.points.size(), [&](std::size_t i) {
    if (!samples.observable[i]) return;
    std::vector<std::pair<std::uint32_t, float>> near;
    tree.radius(samples.points[i], reach, near);
    for (const auto& [j, squared] : near) {
      const Eigen::Vector3f d = world_points[j] - samples.points[i];
      const double along = std::abs(double(d.dot(samples.normals[i])));
      const double sideways = std::sqrt(std::max(0.0, double(d.squaredNorm()) - along * along));
      if (along <= params.distance && sideways <= params.spacing / 2 * std::sqrt(2.0)) {
        observed[i] = 1;
        break;
      }
    }
  });
  std::size_t count = 0, in_band = 0;
  for (std::size_t i = 0; i < observed.size(); ++i)
    if (observed[i]) ++count, in_band += samples.points[i].z() <= params.max_height;
  Coverage c;
  c.all_surfaces = double(count) / double(samples.observable_count);
  c.in_band = samples.observable_in_band > 0 ? double(in_band) / double(samples.observable_in_band) : 0.0;
  return c;
}

}  // namespace semap::explore
