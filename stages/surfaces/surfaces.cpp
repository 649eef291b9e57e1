#include "surfaces.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "semap/common/geometry.hpp"
#include "semap/common/kdtree.hpp"
#include "semap/common/random.hpp"
#include "semap/common/union_find.hpp"

namespace semap::surfaces {

Frame::Frame(const Eigen::Vector3d& up_direction) : up(up_direction.normalized()) {
  // e0 along the world x where it is not up; the frame right-handed.
  const Eigen::Vector3d seed = std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  e0 = (seed - seed.dot(up) * up).normalized();
  e1 = up.cross(e0);
}

namespace {

struct PlaneFit {
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();
  std::vector<std::uint32_t> inliers;
  std::size_t drawn_inliers = 0;  // the winning hypothesis's inliers, scaled from the subset to the points
};

double plane_distance(const Eigen::Vector4d& plane, const Eigen::Vector3f& p) {
  return std::abs(plane.head<3>().dot(p.cast<double>()) + plane[3]);
}

double median(std::vector<double> v) { return median_and_mad(std::move(v)).median; }

// The largest plane of `remaining`: RANSAC scored on an evenly spread subset of at most 4000
// points, stopping once 99.9 % sure; then every inlier, a least-squares refit, every inlier again.
// With `level` (gravity known), a plane within horizontal_deg of level is first refitted level, at
// its inliers' median height: a plane tilted by a few degrees slices through a table, a counter and
// the drawers' tops at once and has more inliers than any of them, and a least-squares refit of
// such a slice stays tilted (the small test kitchen's table came out in pieces or whole on 3
// points' noise).
PlaneFit largest_plane(const PointCloud& cloud, const std::vector<std::uint32_t>& remaining, const Params& p, Rng& rng,
                       const Eigen::Vector3d* level = nullptr) {
  PlaneFit fit;
  if (remaining.size() < 3) return fit;
  const bool normals = cloud.has_normals();
  const double cos_normal = std::cos(p.normal_deg * M_PI / 180);
  const double sin_grazing = std::sin(p.grazing_deg * M_PI / 180);
  const Eigen::Vector3d sensor = cloud.sensor_origin.cast<double>();
  const double cos_level = std::cos(p.horizontal_deg * M_PI / 180);
  // Whether point i's normal agrees with a plane it lies within `distance` of. With `level`, a
  // point whose normal is level is a surface's and no tilted plane's: a plane tilted past
  // horizontal_deg that slices through a table would otherwise take the table's points with it.
  auto normal_agrees = [&](const Eigen::Vector4d& plane, std::uint32_t i) {
    if (!normals || !cloud.normals[i].allFinite()) return true;
    if (level && std::abs(plane.head<3>().dot(*level)) < cos_level &&
        std::abs(double(cloud.normals[i].cast<double>().dot(*level))) >= cos_level)
      return false;
    if (std::abs(double(cloud.normals[i].cast<double>().dot(plane.head<3>()))) >= cos_normal) return true;
    // Seen at a grazing angle a point's normal is the scan lines' noise, not the surface's.
    const Eigen::Vector3d ray = cloud.points[i].cast<double>() - sensor;
    const double along = ray.dot(plane.head<3>());
    return along * along < sin_grazing * sin_grazing * ray.squaredNorm();
  };
  const std::size_t subset_size = std::min<std::size_t>(remaining.size(), 4000);
  std::vector<std::uint32_t> subset(subset_size);
  for (std::size_t k = 0; k < subset_size; ++k) subset[k] = remaining[k * remaining.size() / subset_size];
  // The subset's coordinates side by side in doubles: the hypotheses' distance test (most of the
  // stage's time) then reads them in order, the same arithmetic as plane_distance.
  std::vector<double> xs(subset_size), ys(subset_size), zs(subset_size);
  for (std::size_t k = 0; k < subset_size; ++k) {
    const Eigen::Vector3d q = cloud.points[subset[k]].cast<double>();
    xs[k] = q.x(), ys[k] = q.y(), zs[k] = q.z();
  }
  // Local sampling: the second and third points from the first's cell and its neighbours. Drawn
  // anywhere, three points of a 700-point table among 10 000 come up once in 3000 draws, and the
  // table is missed at random (1000 iterations); drawn near the first, once it lies on the table.
  const bool local = p.sample_radius > 0;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  if (local)
    for (auto i : remaining) cells[voxel_key(cloud.points[i], p.sample_radius)].push_back(i);
  std::vector<std::uint32_t> nearby;
  auto draw_near = [&](std::uint32_t first) {
    nearby.clear();
    const Eigen::Vector3f q = cloud.points[first];
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3f offset = Eigen::Vector3f(float(dx), float(dy), float(dz)) * float(p.sample_radius);
          const auto it = cells.find(voxel_key(q + offset, p.sample_radius));
          if (it != cells.end()) nearby.insert(nearby.end(), it->second.begin(), it->second.end());
        }
  };
  std::size_t best = 0;
  Eigen::Vector4d best_plane = Eigen::Vector4d::Zero();
  double needed = p.iterations;
  for (int it = 0; it < p.iterations && it < needed; ++it) {
    const std::uint32_t first = remaining[rng.below(remaining.size())];
    if (local) draw_near(first);
    const auto& pool = local ? nearby : remaining;
    const Eigen::Vector3d a = cloud.points[first].cast<double>();
    const Eigen::Vector3d b = cloud.points[pool[rng.below(pool.size())]].cast<double>();
    const Eigen::Vector3d c = cloud.points[pool[rng.below(pool.size())]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    const Eigen::Vector4d plane(n.normalized().x(), n.normalized().y(), n.normalized().z(), -n.normalized().dot(a));
    // In blocks: the distance test without branches (the compiler vectorises it), then the
    // normal test for the few points near the plane; a hypothesis that can no longer beat the
    // best is done (the same best either way).
    std::size_t count = 0;
    constexpr std::size_t kBlock = 256;
    std::array<std::uint8_t, kBlock> near;
    const double pa = plane[0], pb = plane[1], pc = plane[2], pd = plane[3], distance = p.distance;
    for (std::size_t from = 0; from < subset_size; from += kBlock) {
      const std::size_t n_block = std::min(kBlock, subset_size - from);
      const double *x = xs.data() + from, *y = ys.data() + from, *z = zs.data() + from;
      for (std::size_t j = 0; j < n_block; ++j) near[j] = std::abs(pa * x[j] + pb * y[j] + pc * z[j] + pd) <= distance;
      for (std::size_t j = 0; j < n_block; ++j)
        if (near[j]) count += normal_agrees(plane, subset[from + j]);
      if (count + (subset_size - from - n_block) <= best) break;
    }
    if (count > best) {
      best = count, best_plane = plane;
      const double w = double(count) / double(subset_size);
      needed = w >= 1 ? 1 : std::log(0.001) / std::log(1 - w * w * w);
    }
  }
  if (best == 0) return fit;
  fit.drawn_inliers = best * remaining.size() / subset_size;
  double band = p.distance;
  // Near level with gravity known: first the level plane at the inliers' median height picks the
  // one surface the slice mostly holds; then a least-squares refit of that surface's points alone
  // (a board seen from 5 m, just under the laser, is level only to the scan's own few mm).
  const bool snap = level && std::abs(best_plane.head<3>().dot(*level)) >= cos_level;
  const int rounds = snap ? 3 : 2;
  for (int round = 0; round < rounds; ++round) {
    std::vector<std::uint32_t> in;
    for (auto i : remaining)
      if (plane_distance(best_plane, cloud.points[i]) <= band && normal_agrees(best_plane, i)) in.push_back(i);  // band <= distance
    if (in.size() < 3) break;
    fit.inliers = std::move(in);
    if (round == rounds - 1) break;
    std::vector<Eigen::Vector3d> points;
    for (auto i : fit.inliers) points.push_back(cloud.points[i].cast<double>());
    if (snap && round == 0) {
      const Eigen::Vector3d normal = best_plane.head<3>().dot(*level) > 0 ? *level : Eigen::Vector3d(-*level);
      std::vector<double> heights;
      for (const auto& q : points) heights.push_back(normal.dot(q));
      best_plane << normal, -median(heights);
      continue;
    }
    best_plane = fit_plane(points, best_plane.head<3>());
    // The final band from the plane's own noise: five robust sigmas of the inliers' signed
    // distances, at most `distance` (what lies just above the surface, the foot of an object
    // standing on it, is not the surface's).
    if (p.noise_band) {
      std::vector<double> signed_distance;
      for (const auto& q : points) signed_distance.push_back(best_plane.head<3>().dot(q) + best_plane[3]);
      const auto stats = median_and_mad(signed_distance);
      band = std::clamp(5 * 1.4826 * stats.mad + std::abs(stats.median), p.distance / 4, p.distance);
    }
  }
  fit.plane = best_plane;
  return fit;
}

// Narrower than `width` across its principal direction (between the 5th and 95th percentiles).
bool narrow(const Surface& s, const Frame& frame, double width) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> q;
  for (const auto& p : s.points) q.push_back(frame.level(p)), mean += q.back();
  mean /= double(q.size());
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const auto& x : q) covariance += (x - mean) * (x - mean).transpose();
  const Eigen::Vector2d minor = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance).eigenvectors().col(0);
  std::vector<double> across;
  for (const auto& x : q) across.push_back((x - mean).dot(minor));
  std::sort(across.begin(), across.end());
  const std::size_t lo = std::size_t(0.05 * double(across.size() - 1)), hi = std::size_t(0.95 * double(across.size() - 1));
  return across[hi] - across[lo] < width;
}

// Euclidean clusters of dense points through one representative per voxel of a tenth of the
// tolerance: a 300 000-point camera cloud has thousands of points within 10 cm of each point.
// Points share their voxel's cluster (within 1.7 % of the tolerance of the exact answer).
std::vector<std::vector<std::uint32_t>> thinned_clusters(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& members,
                                                         double tolerance) {
  const double voxel = tolerance / 10;
  std::unordered_map<std::uint64_t, std::uint32_t> representative;  // voxel -> index into reps
  std::vector<std::uint32_t> reps, rep_of(members.size());
  for (std::size_t k = 0; k < members.size(); ++k) {
    const auto [it, added] = representative.emplace(voxel_key(points[members[k]], voxel), std::uint32_t(reps.size()));
    if (added) reps.push_back(members[k]);
    rep_of[k] = it->second;
  }
  if (reps.size() == members.size()) return euclidean_clusters(points, members, tolerance, 1);
  std::vector<std::uint32_t> sorted_reps = reps;
  std::sort(sorted_reps.begin(), sorted_reps.end());
  const auto rep_clusters = euclidean_clusters(points, sorted_reps, tolerance, 1);
  std::unordered_map<std::uint32_t, std::uint32_t> cluster_of_point;  // representative's point index -> cluster
  for (std::uint32_t c = 0; c < rep_clusters.size(); ++c)
    for (auto i : rep_clusters[c]) cluster_of_point[i] = c;
  std::vector<std::vector<std::uint32_t>> out(rep_clusters.size());
  for (std::size_t k = 0; k < members.size(); ++k) out[cluster_of_point[reps[rep_of[k]]]].push_back(members[k]);
  for (auto& c : out) std::sort(c.begin(), c.end());
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.front() < b.front(); });
  return out;
}

// A camera's organized cloud: whether the gap between two pieces of one plane is what stands in
// front of it, along the image line between their closest points. Each pixel on the line is one
// of the pieces, no return (the shadow a Kinect casts beside an object) or a point nearer the
// camera than the plane along its ray (the object). A pixel on or behind the plane that is not
// the pieces' (the floor past a table's edge, another table) is a real gap.
bool gap_is_occluded(const PointCloud& cloud, const Eigen::Vector4d& plane, const std::vector<std::uint32_t>& a,
                     const std::vector<std::uint32_t>& b, const std::vector<int>& piece_of, double max_gap) {
  // The closest points within a few millimetres: both pieces thinned to at most 4000 points.
  std::vector<Eigen::Vector3f> a_points;
  std::vector<std::uint32_t> a_index;
  for (std::size_t k = 0; k < a.size(); k += std::max<std::size_t>(1, a.size() / 4000))
    a_points.push_back(cloud.points[a[k]]), a_index.push_back(a[k]);
  const KdTree tree(a_points);
  std::vector<std::uint32_t> index;
  std::vector<float> squared;
  float best = std::numeric_limits<float>::infinity();
  std::uint32_t from = 0, to = 0;
  for (std::size_t k = 0; k < b.size(); k += std::max<std::size_t>(1, b.size() / 4000))
    if (tree.knn(cloud.points[b[k]], 1, index, squared) == 1 && squared[0] < best)
      best = squared[0], from = a_index[index[0]], to = b[k];
  if (!(std::sqrt(double(best)) <= max_gap)) return false;
  const int w = int(cloud.width);
  const int x0 = int(from % cloud.width), y0 = int(from / cloud.width), x1 = int(to % cloud.width),
            y1 = int(to / cloud.width);
  const int steps = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
  const Eigen::Vector3d sensor = cloud.sensor_origin.cast<double>(), normal = plane.head<3>();
  const double sensor_side = normal.dot(sensor) + plane[3];
  for (int k = 1; k < steps; ++k) {
    const int x = x0 + int(std::lround(double(k) * (x1 - x0) / steps)),
              y = y0 + int(std::lround(double(k) * (y1 - y0) / steps));
    const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
    if (piece_of[i] >= 0 || !cloud.points[i].allFinite()) continue;
    // In front: on the sensor's side of the plane by more than a noise band.
    const double side = normal.dot(cloud.points[i].cast<double>()) + plane[3];
    if (side * sensor_side > 0 && std::abs(side) > 0.01) continue;
    return false;
  }
  return true;
}

// Pieces of one plane that a shadow split (gap_is_occluded) joined, in the order of their first point.
std::vector<std::vector<std::uint32_t>> join_shadowed_pieces(const PointCloud& cloud, const Eigen::Vector4d& plane,
                                                             std::vector<std::vector<std::uint32_t>> pieces,
                                                             const Params& p) {
  const bool organized = cloud.height > 1 && std::size_t(cloud.width) * cloud.height == cloud.size();
  if (!organized || p.shadow_gap <= 0 || pieces.size() < 2) return pieces;
  std::vector<std::size_t> candidates;  // pieces big enough to be part of a surface
  for (std::size_t k = 0; k < pieces.size(); ++k)
    if (pieces[k].size() >= p.fragment_min_points) candidates.push_back(k);
  std::vector<int> piece_of(cloud.size(), -1);
  for (auto k : candidates)
    for (auto i : pieces[k]) piece_of[i] = int(k);
  UnionFind sets(pieces.size());
  for (std::size_t u = 0; u < candidates.size(); ++u)
    for (std::size_t v = u + 1; v < candidates.size(); ++v) {
      const std::size_t a = candidates[u], b = candidates[v];
      if (sets.find(a) != sets.find(b) && gap_is_occluded(cloud, plane, pieces[a], pieces[b], piece_of, p.shadow_gap))
        sets.join(a, b);
    }
  std::map<std::size_t, std::vector<std::uint32_t>> joined;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    auto& to = joined[sets.find(k)];
    to.insert(to.end(), pieces[k].begin(), pieces[k].end());
  }
  std::vector<std::vector<std::uint32_t>> out;
  for (auto& [first, members] : joined) {
    std::sort(members.begin(), members.end());
    out.push_back(std::move(members));
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.front() < y.front(); });
  return out;
}

}  // namespace

std::vector<Eigen::Vector3f> organized_normals(const PointCloud& cloud, int pixels, double step) {
  const Eigen::Vector3f missing = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<Eigen::Vector3f> normals(cloud.size(), missing);
  const int w = int(cloud.width), h = int(cloud.height);
  if (h <= 1 || std::size_t(w) * std::size_t(h) != cloud.size()) return normals;
  auto at = [&](int r, int c) -> const Eigen::Vector3f& { return cloud.points[std::size_t(r) * std::size_t(w) + std::size_t(c)]; };
  const int k = pixels;
  for (int r = k; r + k < h; ++r)
    for (int c = k; c + k < w; ++c) {
      const Eigen::Vector3f& p = at(r, c);
      const Eigen::Vector3f &left = at(r, c - k), &right = at(r, c + k), &up = at(r - k, c), &down = at(r + k, c);
      if (!p.allFinite() || !left.allFinite() || !right.allFinite() || !up.allFinite() || !down.allFinite()) continue;
      if ((left - p).norm() > step || (right - p).norm() > step || (up - p).norm() > step || (down - p).norm() > step) continue;
      const Eigen::Vector3f n = (right - left).cross(down - up);
      if (n.norm() > 0) normals[std::size_t(r) * std::size_t(w) + std::size_t(c)] = n.normalized();
    }
  return normals;
}

void outline(Surface& s, const Frame& frame) {
  std::vector<Eigen::Vector2d> level;
  std::unordered_set<std::uint64_t> cells;
  for (const auto& p : s.points) {
    const Eigen::Vector2d q = frame.level(p);
    level.push_back(q);
    cells.insert((std::uint64_t(std::int64_t(std::floor(q.x() / 0.02)) & 0xFFFFFFFF) << 32) | (std::uint64_t(std::int64_t(std::floor(q.y() / 0.02))) & 0xFFFFFFFF));
  }
  s.hull = convex_hull(std::move(level));
  s.hull_area = polygon_area(s.hull);
  s.area = double(cells.size()) * 0.02 * 0.02;
}

std::vector<Surface> scan_surfaces(const PointCloud& cloud, const Frame& frame, const Params& p, std::uint64_t seed, int scan, ScanReport& report) {
  Rng rng(seed);
  std::vector<std::uint32_t> remaining;
  for (std::uint32_t i = 0; i < cloud.size(); ++i)
    if (cloud.points[i].allFinite()) remaining.push_back(i);
  const double cos_level = std::cos(p.horizontal_deg * M_PI / 180);
  std::vector<Surface> found;
  // A point of a wall, not of a surface: the cloud goes on straight above it and straight below it
  // (4 to 14 cm up and down, in its 2 cm column). A surface's edge has its front below only, a
  // point beside an object standing on it has the object above only.
  std::unordered_set<std::uint64_t> occupied;
  auto column_key = [&](const Eigen::Vector3f& q, int dz) {
    const Eigen::Vector2d l = frame.level(q);
    const auto x = std::int64_t(std::floor(l.x() / 0.02)), y = std::int64_t(std::floor(l.y() / 0.02));
    const auto z = std::int64_t(std::floor(frame.up.dot(q.cast<double>()) / 0.02)) + dz;
    return (std::uint64_t(x & 0x1FFFFF) << 42) | (std::uint64_t(y & 0x1FFFFF) << 21) | std::uint64_t(z & 0x1FFFFF);
  };
  auto walled = [&](std::uint32_t i) {
    if (occupied.empty())
      for (const auto& q : cloud.points)
        if (q.allFinite()) occupied.insert(column_key(q, 0));
    bool above = false, below = false;
    for (int dz = 2; dz <= 7 && !(above && below); ++dz) {
      above = above || occupied.count(column_key(cloud.points[i], dz));
      below = below || occupied.count(column_key(cloud.points[i], -dz));
    }
    return above && below;
  };
  // A draw whose best hypothesis held min_points but refits to fewer is a slice through several
  // things, not the end: up to three fresh draws before the scan is done.
  for (int misses = 0; misses < 3;) {
    PlaneFit fit = largest_plane(cloud, remaining, p, rng, p.height_band ? &frame.up : nullptr);
    if (fit.inliers.size() < p.min_points) {
      if (fit.drawn_inliers < p.min_points) break;
      ++misses;
      continue;
    }
    misses = 0;
    ++report.planes;
    const double up_dot = fit.plane.head<3>().dot(frame.up);
    const double plane_height = std::abs(up_dot) > 1e-9 ? -fit.plane[3] / up_dot : 0.0;
    if (std::abs(up_dot) >= cos_level && p.height_band && (plane_height < p.min_height - p.distance || plane_height > p.max_height + p.distance)) {
      ++report.horizontal;
      ++report.out_of_band;  // the floor, the ceiling: not clustered at all (the floor is most of a scan)
    } else if (std::abs(up_dot) >= cos_level) {
      ++report.horizontal;
      // The plane's points that are no wall's, in connected parts.
      std::vector<std::uint32_t> level;
      for (auto i : fit.inliers)
        if (!p.drop_wall_points || !walled(i)) level.push_back(i);
      for (auto& cluster :
           join_shadowed_pieces(cloud, fit.plane, thinned_clusters(cloud.points, level, p.cluster_tolerance), p)) {
        // Below min_points: Trevor et al. drop it; kept as a fragment it may join a surface of
        // its height that passed the rule (an end of a counter a scan saw only a little of).
        const bool fragment = cluster.size() < p.min_points;
        if (fragment) {
          ++report.small_clusters;
          if (cluster.size() >= 50) report.lost_cluster_sizes.push_back(cluster.size());
          if (!p.join_fragments || cluster.size() < p.fragment_min_points) continue;
        }
        Surface s;
        s.fragment = fragment;
        std::vector<double> heights;
        for (auto i : cluster) heights.push_back(frame.up.dot(cloud.points[i].cast<double>())), s.points.push_back(cloud.points[i]);
        s.height = median(heights);
        if (p.height_band && (s.height < p.min_height || s.height > p.max_height)) {
          report.out_of_band += !fragment;
          continue;
        }
        s.normal = fit.plane.head<3>().dot(frame.up) >= 0 ? Eigen::Vector3d(fit.plane.head<3>()) : Eigen::Vector3d(-fit.plane.head<3>());
        s.indices = std::move(cluster);
        s.scans = {scan};
        outline(s, frame);
        std::unordered_set<std::uint64_t> cells;
        for (const auto& q : s.points) {
          const Eigen::Vector2d l = frame.level(q);
          cells.insert((std::uint64_t(std::int64_t(std::floor(l.x() / p.cluster_tolerance))) << 32) ^
                       std::uint64_t(std::uint32_t(std::int64_t(std::floor(l.y() / p.cluster_tolerance)))));
        }
        if (double(cells.size()) * p.cluster_tolerance * p.cluster_tolerance < p.min_fill * s.hull_area || narrow(s, frame, p.min_width)) {
          report.sparse += !fragment;
          continue;
        }
        // Seen from above: the sensor over the surface at its median elevation.
        const Eigen::Vector3d sensor = cloud.sensor_origin.cast<double>();
        std::vector<double> elevation;
        for (const auto& q : s.points) {
          const Eigen::Vector3d d = sensor - q.cast<double>();
          const double rise = d.dot(frame.up), across = (d - rise * frame.up).norm();
          elevation.push_back(std::atan2(rise, across));
        }
        if (median(elevation) < p.min_elevation_deg * M_PI / 180) {
          report.not_from_above += !fragment;
          continue;
        }
        report.fragments += fragment;
        found.push_back(std::move(s));
      }
    }
    // Either way its inliers are done.
    std::vector<std::uint32_t> rest;
    rest.reserve(remaining.size());
    std::set_difference(remaining.begin(), remaining.end(), fit.inliers.begin(), fit.inliers.end(), std::back_inserter(rest));
    remaining.swap(rest);
  }
  return found;
}

Eigen::Vector3d estimate_up(const PointCloud& cloud, const Params& p, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::uint32_t> finite;
  for (std::uint32_t i = 0; i < cloud.size(); ++i)
    if (cloud.points[i].allFinite()) finite.push_back(i);
  const PlaneFit fit = largest_plane(cloud, finite, p, rng);
  if (fit.inliers.empty()) return Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (auto i : fit.inliers) centroid += cloud.points[i].cast<double>();
  centroid /= double(fit.inliers.size());
  const Eigen::Vector3d n = fit.plane.head<3>();
  return n.dot(cloud.sensor_origin.cast<double>() - centroid) >= 0 ? n : Eigen::Vector3d(-n);
}

std::vector<Surface> merge_surfaces(std::vector<Surface> all, const Frame& frame, const Params& p) {
  const std::size_t n = all.size();
  UnionFind sets(n);
  std::vector<Eigen::AlignedBox2d> boxes(n);
  for (std::size_t i = 0; i < n; ++i)
    for (const auto& q : all[i].hull) boxes[i].extend(q);
  std::vector<std::unique_ptr<KdTree>> trees(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      // merge_distance allows for registration error between scans; one scan's own surfaces differ
      // by noise only, so they (and fragments) join within fragment_height: a box standing 3 cm
      // tall on a table is not the table.
      const bool same_scan = all[i].scans == all[j].scans;
      const double height_tolerance =
          all[i].fragment || all[j].fragment || same_scan ? p.fragment_height : p.merge_distance;
      if (sets.find(i) == sets.find(j) || std::abs(all[i].height - all[j].height) > height_tolerance) continue;
      Eigen::AlignedBox2d grown = boxes[i];
      grown.extend(boxes[i].min() - Eigen::Vector2d::Constant(p.merge_distance)).extend(boxes[i].max() + Eigen::Vector2d::Constant(p.merge_distance));
      if (!grown.intersects(boxes[j])) continue;
      if (!trees[i]) trees[i] = std::make_unique<KdTree>(all[i].points);
      std::vector<std::uint32_t> index;
      std::vector<float> squared;
      const std::size_t stride = std::max<std::size_t>(1, all[j].points.size() / 4000);
      for (std::size_t k = 0; k < all[j].points.size(); k += stride)
        if (trees[i]->knn(all[j].points[k], 1, index, squared) == 1 && squared[0] <= p.merge_distance * p.merge_distance) {
          sets.join(i, j);
          break;
        }
    }
  // Groups in the order of their first member; points thinned to one per voxel.
  std::map<std::size_t, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < n; ++i) groups[sets.find(i)].push_back(i);
  std::vector<std::pair<std::size_t, Surface>> ordered;
  for (auto& [root_of_group, members] : groups) {
    if (std::all_of(members.begin(), members.end(), [&](std::size_t m) { return all[m].fragment; })) continue;
    Surface merged;
    std::unordered_set<std::uint64_t> voxels;
    std::vector<double> heights;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (auto m : members) {
      auto& s = all[m];
      for (std::size_t k = 0; k < s.points.size(); ++k) {
        if (p.thin_voxel > 0 && !voxels.insert(voxel_key(s.points[k], p.thin_voxel)).second) continue;
        merged.points.push_back(s.points[k]);
        heights.push_back(frame.up.dot(s.points[k].cast<double>()));
      }
      if (members.size() == 1) merged.indices = s.indices;
      merged.scans.insert(merged.scans.end(), s.scans.begin(), s.scans.end());
      normal += s.normal * double(s.points.size());
    }
    std::sort(merged.scans.begin(), merged.scans.end());
    merged.scans.erase(std::unique(merged.scans.begin(), merged.scans.end()), merged.scans.end());
    merged.height = median(heights);
    merged.normal = normal.normalized();
    outline(merged, frame);
    ordered.emplace_back(members.front(), std::move(merged));
  }
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Surface> out;
  for (auto& [first, s] : ordered) out.push_back(std::move(s));
  return out;
}

}  // namespace semap::surfaces
