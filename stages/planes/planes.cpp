#include "planes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <set>
#include <unordered_set>

#include <tbb/parallel_for.h>

#include "outline_ends.hpp"
#include "semap/common/random.hpp"

namespace semap::planes {
namespace {

// The normals RANSAC votes with: at most this many, taken at an even stride (fast, and the
// same for any thread count).
constexpr std::size_t kAxisSample = 20000;

std::vector<Eigen::Vector3d> sampled_normals(const PointCloud& cloud) {
  std::vector<Eigen::Vector3d> all;
  if (!cloud.has_normals()) return all;
  for (const auto& n : cloud.normals)
    if (n.allFinite() && n.squaredNorm() > 0.5f) all.push_back(n.cast<double>().normalized());
  if (all.size() <= kAxisSample) return all;
  std::vector<Eigen::Vector3d> sample;
  const double stride = double(all.size()) / kAxisSample;
  for (std::size_t i = 0; i < kAxisSample; ++i) sample.push_back(all[std::size_t(i * stride)]);
  return sample;
}

// The direction most normals agree with (either sign); `perpendicular_to` restricts both the
// candidates and the voters to directions orthogonal to it.
Eigen::Vector3d dominant_direction(const std::vector<Eigen::Vector3d>& normals, const Params& params, Rng& rng,
                                   const Eigen::Vector3d* perpendicular_to) {
  const double cos_vote = std::cos(params.axis_angle_deg * M_PI / 180);
  const double sin_vote = std::sin(params.axis_angle_deg * M_PI / 180);
  std::vector<Eigen::Vector3d> pool;
  for (const auto& n : normals) {
    if (!perpendicular_to) {
      pool.push_back(n);
      continue;
    }
    if (std::abs(n.dot(*perpendicular_to)) > sin_vote) continue;
    pool.push_back((n - n.dot(*perpendicular_to) * *perpendicular_to).normalized());
  }
  if (pool.empty()) {  // nothing to vote: any direction that satisfies the constraint
    if (!perpendicular_to) return Eigen::Vector3d::UnitZ();
    Eigen::Vector3d any = perpendicular_to->cross(Eigen::Vector3d::UnitX());
    if (any.norm() < 0.1) any = perpendicular_to->cross(Eigen::Vector3d::UnitY());
    return any.normalized();
  }
  auto votes = [&](const Eigen::Vector3d& axis) {
    std::size_t count = 0;
    for (const auto& n : pool) count += std::abs(n.dot(axis)) >= cos_vote;
    return count;
  };
  Eigen::Vector3d best = pool.front();
  std::size_t best_votes = 0;
  for (int it = 0; it < params.axis_iterations; ++it) {
    const Eigen::Vector3d& candidate = pool[rng.below(pool.size())];
    const std::size_t v = votes(candidate);
    if (v > best_votes) best_votes = v, best = candidate;
  }
  for (int refine = 0; refine < 2; ++refine) {  // mean of the voters, signs aligned
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& n : pool)
      if (std::abs(n.dot(best)) >= cos_vote) sum += n.dot(best) >= 0 ? n : Eigen::Vector3d(-n);
    if (perpendicular_to) sum -= sum.dot(*perpendicular_to) * *perpendicular_to;
    if (sum.norm() > 0) best = sum.normalized();
  }
  return best;
}

// The plane through the points with its normal within `eps` of `axis` (which gives the sign);
// a least-squares normal that tilts further is replaced by the axis itself.
Eigen::Vector4d constrained_plane(const PointCloud& cloud, const std::vector<std::uint32_t>& members, const Eigen::Vector3d& axis,
                                  double eps) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(members.size());
  for (auto m : members) points.push_back(cloud.points[m].cast<double>());
  Eigen::Vector4d plane = fit_plane(points, axis);
  if (std::acos(std::clamp(plane.head<3>().dot(axis), -1.0, 1.0)) > eps) {
    double mean = 0;
    for (const auto& p : points) mean += axis.dot(p);
    mean /= double(points.size());
    plane << axis, -mean;
  }
  return plane;
}

std::uint64_t cell_key(const Eigen::Vector2d& q, double cell) {
  const auto ix = std::int64_t(std::floor(q.x() / cell)), iy = std::int64_t(std::floor(q.y() / cell));
  return (std::uint64_t(ix + (1 << 30)) << 32) ^ std::uint64_t(iy + (1 << 30));
}

constexpr double kFaceReach = 0.05;  // m: top points this close to the last one are moved onto a face that ends the surface

struct Candidate {
  Plane plane;
  std::size_t source = 0;  // the slab (one offset along one axis) it is a connected part of
  bool facing_up = false, facing_down = false;
  double height = 0;  // centroid along up
  double top = 0, bottom = 0;  // vertical planes: hull extent along up
  std::vector<Eigen::Vector2d> face;  // horizontal: the top face's points in (u, v), to trim the outline by
  std::vector<double> face_weight;    // and the measured points each stands for
  int pool = -1;                      // the axis direction (and sign) it was found along
};

void label_planes(const PointCloud& cloud, std::vector<Candidate>& found, const Params& params, const Eigen::Vector3d& up, Report& report) {
  // The floor: the largest upward surface near the lowest large one; the ceiling: the largest
  // downward surface well above the floor (the highest could be a small patch at its height).
  int floor = -1, ceiling = -1;
  double lowest = 1e9;
  for (const auto& c : found)
    if (c.facing_up && c.plane.area >= params.min_floor_area) lowest = std::min(lowest, c.height);
  for (std::size_t i = 0; i < found.size(); ++i) {
    const auto& c = found[i];
    if (c.facing_up && c.plane.area >= params.min_floor_area && c.height <= lowest + 0.3 &&
        (floor < 0 || c.plane.area > found[std::size_t(floor)].plane.area))
      floor = int(i);
  }
  for (std::size_t i = 0; i < found.size(); ++i) {
    const auto& c = found[i];
    if (c.facing_down && c.plane.area >= params.min_floor_area && (floor < 0 || c.height > found[std::size_t(floor)].height + 1.5) &&
        (ceiling < 0 || c.plane.area > found[std::size_t(ceiling)].plane.area))
      ceiling = int(i);
  }
  report.found_floor = floor >= 0;
  report.found_ceiling = ceiling >= 0;
  const double floor_height = floor >= 0 ? found[floor].height : 0.0;
  for (std::size_t i = 0; i < found.size(); ++i) {
    auto& c = found[i];
    if (int(i) == floor) c.plane.label = Label::Floor;
    else if (int(i) == ceiling) c.plane.label = Label::Ceiling;
    else if (c.facing_down) c.plane.label = Label::Underside;
    else if (!c.facing_up) {
      const bool reaches_ceiling = ceiling >= 0 ? c.top >= found[ceiling].height - params.wall_ceiling_gap
                                                : c.top - std::max(c.bottom, floor_height) >= 2.0;
      c.plane.label = reaches_ceiling ? Label::Wall : Label::Front;
    }
  }
  // A wall seen in parts (furniture in front of it hides a band) is still one wall: parts of
  // a wall's slab below or above it are wall too.
  for (auto& c : found) {
    if (c.plane.label != Label::Front) continue;
    double lo = 1e9, hi = -1e9;
    for (const auto& q : c.plane.hull) lo = std::min(lo, q.x()), hi = std::max(hi, q.x());
    for (const auto& w : found) {
      if (w.plane.label != Label::Wall || w.source != c.source) continue;
      double wlo = 1e9, whi = -1e9;
      for (const auto& q : w.plane.hull) wlo = std::min(wlo, q.x()), whi = std::max(whi, q.x());
      if (std::min(hi, whi) - std::max(lo, wlo) > 0.5 * (hi - lo)) c.plane.label = Label::Wall;
    }
  }
  // Horizontal surfaces: a counter top has a front's top edge just below its edge, a table
  // stands at table height with none, the rest are shelves.
  for (auto& c : found) {
    if (!c.facing_up || c.plane.label == Label::Floor) continue;
    const PlaneFrame top_frame = c.plane.frame(up);
    // A front's points just below the surface, under its outline.
    std::size_t front_below = 0;
    for (const auto& f : found) {
      if (f.facing_up || f.facing_down || f.plane.label != Label::Front || f.bottom > c.height || f.top < c.height - params.counter_front_gap) continue;
      for (auto i : f.plane.inliers) {
        const Eigen::Vector3d p = cloud.points[i].cast<double>();
        const double below = c.height - p.dot(up);
        if (below >= 0 && below <= params.counter_front_gap && inside_convex(c.plane.hull, top_frame.to_plane(p), 0.10)) ++front_below;
      }
    }
    const double above_floor = c.height - floor_height;
    if (front_below >= 10) c.plane.label = Label::CounterTop;
    else if (floor >= 0 && above_floor >= params.table_min_height && above_floor <= params.table_max_height) c.plane.label = Label::Table;
    else if (floor < 0 && params.estimate_up && c.plane.area >= params.table_min_area)
      c.plane.label = Label::Table;
    else c.plane.label = Label::Shelf;
  }
}

}  // namespace

Eigen::Matrix3d main_axes(const PointCloud& cloud, const Params& params, std::uint64_t seed) {
  Rng rng(seed);
  const auto normals = sampled_normals(cloud);
  const Eigen::Vector3d first = dominant_direction(normals, params, rng, nullptr);
  const Eigen::Vector3d second = dominant_direction(normals, params, rng, &first);
  std::array<Eigen::Vector3d, 3> axes = {first, second, first.cross(second).normalized()};
  int up = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(axes[k].z()) > std::abs(axes[up].z())) up = k;
  Eigen::Vector3d up_axis = axes[up].z() >= 0 ? axes[up] : Eigen::Vector3d(-axes[up]);
  if (params.estimate_up) {
    // The largest plane's normal, towards the sensor from the cloud's middle.
    up = 0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    std::size_t finite = 0;
    for (const auto& p : cloud.points)
      if (p.allFinite()) centroid += p.cast<double>(), ++finite;
    if (finite > 0) centroid /= double(finite);
    up_axis = first.dot(cloud.sensor_origin.cast<double>() - centroid) >= 0 ? first : Eigen::Vector3d(-first);
  }
  const Eigen::Vector3d& a = axes[(up + 1) % 3];
  const Eigen::Vector3d& b = axes[(up + 2) % 3];
  Eigen::Vector3d h1 = std::abs(a.x()) >= std::abs(b.x()) ? a : b;  // the one nearer the world's x
  if (h1.x() < 0) h1 = -h1;
  Eigen::Matrix3d out;
  out.col(0) = h1;
  out.col(1) = up_axis.cross(h1).normalized();
  out.col(2) = up_axis;
  return out;
}

// Range noise at grazing incidence puts a sparse layer of points a few cm off a surface, which
// the slabs find as a plane of its own once the surface's slab is taken; handles in front of
// fronts would be its inliers. Such a part is parallel to the surface (the same pool), lies
// mostly over its outline and has a small share of its measured density.
bool scatter_of_a_found_surface(const PointCloud& cloud, const Candidate& part, const std::vector<Candidate>& found,
                                const Eigen::Vector3d& up, const Params& params) {
  if (params.scatter_reach <= 0) return false;
  auto measured_density = [&](const Candidate& c) {
    double measured = 0;
    for (auto i : c.plane.inliers) measured += measured_points(cloud, i);
    return measured / std::max(c.plane.area, 1e-9);
  };
  const double density = measured_density(part);
  for (const auto& surface : found) {
    if (surface.pool != part.pool) continue;  // one pool: parallel, facing the same way
    const Eigen::Vector4d& s = surface.plane.coefficients;
    if (std::abs(s.head<3>().dot(part.plane.centroid) + s[3]) > params.scatter_reach) continue;
    if (density >= params.scatter_density * measured_density(surface)) continue;
    const PlaneFrame frame = surface.plane.frame(up);
    std::size_t over = 0;
    for (auto i : part.plane.inliers)
      over += inside_convex(surface.plane.hull, frame.to_plane(cloud.points[i].cast<double>()), 0.0);
    if (2 * over >= part.plane.inliers.size()) return true;
  }
  return false;
}

PlaneSet find_planes(const PointCloud& cloud, const Params& params, std::uint64_t seed, Report& report) {
  PlaneSet set;
  set.cloud_points = cloud.size();
  report.points = cloud.size();
  set.axes = main_axes(cloud, params, seed);
  const Eigen::Vector3d up = set.up();
  const double cos_point = std::cos(params.point_normal_deg * M_PI / 180);
  // Six pools: each point joins the axis direction its normal is near (angles under 45
  // degrees keep them disjoint).
  std::array<std::vector<std::uint32_t>, 6> pools;
  std::vector<std::uint32_t> without_normal;  // joined to the surfaces they lie on, at the end of each
  std::vector<char> taken(cloud.size(), 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    const Eigen::Vector3f n = cloud.has_normals() ? cloud.normals[i] : Eigen::Vector3f::Constant(NAN);
    if (!n.allFinite()) {
      without_normal.push_back(std::uint32_t(i));
      continue;
    }
    ++report.with_normal;
    for (int k = 0; k < 3; ++k) {
      const double dot = n.cast<double>().dot(set.axes.col(k));
      if (std::abs(dot) >= cos_point) pools[std::size_t(2 * k + (dot < 0))].push_back(std::uint32_t(i));
    }
  }
  std::vector<Candidate> found;
  auto axis_of = [&](int pool_index) {
    const int k = pool_index / 2;
    return pool_index % 2 ? Eigen::Vector3d(-set.axes.col(k)) : Eigen::Vector3d(set.axes.col(k));
  };
  std::array<std::vector<double>, 6> offsets;  // per pool, ascending with the pool's order
  for (int pi = 0; pi < 6; ++pi) {
    const Eigen::Vector3d along = set.axes.col(pi / 2);
    auto& pool = pools[std::size_t(pi)];
    auto offset = [&](std::uint32_t i) { return along.dot(cloud.points[i].cast<double>()); };
    std::sort(pool.begin(), pool.end(), [&](auto a, auto b) { return offset(a) < offset(b) || (offset(a) == offset(b) && a < b); });
    for (auto i : pool) offsets[std::size_t(pi)].push_back(offset(i));
  }
  // With the normal fixed to an axis, RANSAC's best hypothesis is the densest slab of width
  // 2 x distance along it: found exactly by a sliding window over the sorted offsets.
  auto densest_slab = [&](int pi, std::size_t& begin) {
    const auto& o = offsets[std::size_t(pi)];
    std::size_t best = 0;
    for (std::size_t lo = 0, hi = 0; lo < o.size(); ++lo) {
      while (hi < o.size() && o[hi] - o[lo] <= 2 * params.distance) ++hi;
      if (hi - lo > best) best = hi - lo, begin = lo;
    }
    return best;
  };
  // Keeps the points of pool `pi` for which `drop` is false (order and offsets kept in step).
  // Each pool's densest slab is kept until the pool changes.
  std::array<std::size_t, 6> slab_begin{}, slab_count{};
  std::array<bool, 6> stale;
  stale.fill(true);
  auto filter_pool = [&](int pi, const auto& drop) {
    auto& pool = pools[std::size_t(pi)];
    auto& o = offsets[std::size_t(pi)];
    std::size_t kept = 0;
    for (std::size_t j = 0; j < pool.size(); ++j)
      if (!drop(pool[j])) pool[kept] = pool[j], o[kept] = o[j], ++kept;
    if (kept != pool.size()) stale[std::size_t(pi)] = true;
    pool.resize(kept);
    o.resize(kept);
  };
  // The largest plane first, as iterative RANSAC does: each round takes the densest slab of
  // all six directions.
  for (;;) {
    int pi = -1;
    std::size_t begin = 0, count = 0;
    tbb::parallel_for(0, 6, [&](int candidate) {
      if (!stale[std::size_t(candidate)]) return;
      slab_count[std::size_t(candidate)] = densest_slab(candidate, slab_begin[std::size_t(candidate)]);
      stale[std::size_t(candidate)] = false;
    });
    for (int candidate = 0; candidate < 6; ++candidate)
      if (slab_count[std::size_t(candidate)] > count) count = slab_count[std::size_t(candidate)], begin = slab_begin[std::size_t(candidate)], pi = candidate;
    if (pi < 0 || count < params.min_inliers) break;
    ++report.candidate_planes;
    const int k = pi / 2;
    const Eigen::Vector3d axis = axis_of(pi);
    const auto& pool = pools[std::size_t(pi)];
    const std::vector<std::uint32_t> window(pool.begin() + std::ptrdiff_t(begin), pool.begin() + std::ptrdiff_t(begin + count));
    const Eigen::Vector4d plane = constrained_plane(cloud, window, axis, params.plane_angle_eps);
    auto plane_distance = [&](const Eigen::Vector4d& pl, std::uint32_t i) {
      return std::abs(pl.head<3>().dot(cloud.points[i].cast<double>()) + pl[3]);
    };
    std::vector<std::uint32_t> inliers;
    for (auto i : pool)
      if (plane_distance(plane, i) <= params.distance) inliers.push_back(i);
    if (inliers.empty()) inliers = window;  // cannot happen for a least-squares plane; keeps the loop finite
    std::sort(inliers.begin(), inliers.end());
    filter_pool(pi, [&](std::uint32_t i) { return std::binary_search(inliers.begin(), inliers.end(), i); });
    for (auto& part : euclidean_clusters(cloud.points, inliers, params.cluster_tolerance, 1)) {
      if (part.size() < params.min_cluster) {
        ++report.small_parts;
        continue;
      }
      // Points without a normal (a lone scan line) lying on this part, and connected to it,
      // belong to it.
      const Eigen::Vector4d part_plane = constrained_plane(cloud, part, axis, params.plane_angle_eps);
      std::vector<std::uint32_t> grown = part;
      for (auto i : without_normal)
        if (!taken[i] && plane_distance(part_plane, i) <= params.distance) grown.push_back(i);
      if (grown.size() > part.size()) {
        std::sort(grown.begin(), grown.end());
        for (auto& component : euclidean_clusters(cloud.points, grown, params.cluster_tolerance, 1))
          if (std::binary_search(component.begin(), component.end(), part.front()) ||
              std::any_of(component.begin(), component.end(), [&](std::uint32_t i) { return std::binary_search(part.begin(), part.end(), i); })) {
            std::vector<std::uint32_t> merged;
            std::set_union(part.begin(), part.end(), component.begin(), component.end(), std::back_inserter(merged));
            part.swap(merged);
          }
      }
      for (auto i : part) taken[i] = 1;
      Candidate c;
      c.plane.coefficients = part_plane;
      c.plane.axis = k;
      c.plane.inliers = std::move(part);
      const PlaneFrame frame = c.plane.frame(up);
      std::vector<Eigen::Vector2d> projected;
      projected.reserve(c.plane.inliers.size());
      for (auto i : c.plane.inliers) {
        const Eigen::Vector3d p = cloud.points[i].cast<double>();
        c.plane.centroid += p;
        projected.push_back(frame.to_plane(p));
      }
      c.plane.centroid /= double(c.plane.inliers.size());
      // A surface fills its outline; a chain of points (scan lines whose normals came out
      // wrong, edges) only outlines one.
      std::unordered_set<std::uint64_t> cells;
      for (const auto& q : projected) cells.insert(cell_key(q, params.cluster_tolerance));
      std::vector<double> weight;  // the measured points each projected point stands for
      for (auto i : c.plane.inliers) weight.push_back(measured_points(cloud, i));
      if (k == 2 && params.outline_band > 0) {
        // A horizontal surface's outline from its top face only: the inliers reach down its
        // edge faces, where nearly horizontal beams put range noise across the edge.
        std::vector<Eigen::Vector2d> face;
        std::vector<double> face_weight;
        for (std::size_t j = 0; j < projected.size(); ++j)
          if (plane_distance(part_plane, c.plane.inliers[j]) <= params.outline_band) face.push_back(projected[j]), face_weight.push_back(weight[j]);
        if (face.size() >= 3) projected.swap(face), weight.swap(face_weight);
      }
      // Its ends are trimmed once the walls give the room's directions (below).
      if (k == 2 && params.half_density_ends) c.face = projected, c.face_weight = weight;
      c.plane.hull = convex_hull(std::move(projected));
      c.plane.area = polygon_area(c.plane.hull);
      const double fill = double(cells.size()) * params.cluster_tolerance * params.cluster_tolerance / std::max(c.plane.area, 1e-9);
      if (fill < params.min_fill) {
        ++report.sparse_parts;
        continue;
      }
      c.pool = pi;
      if (scatter_of_a_found_surface(cloud, c, found, up, params)) {
        ++report.scatter_parts;
        continue;
      }
      c.source = report.candidate_planes;
      c.facing_up = k == 2 && pi % 2 == 0;
      c.facing_down = k == 2 && pi % 2 == 1;
      c.height = c.plane.centroid.dot(up);
      c.top = c.bottom = c.height;
      for (const auto& q : c.plane.hull) c.top = std::max(c.top, q.y()), c.bottom = std::min(c.bottom, q.y());
      // A point on this surface belongs to it whatever its normal says: take such points out
      // of the other directions' pools (wrong normals on scan lines would make false planes).
      tbb::parallel_for(0, 6, [&](int other) {  // pools are independent
        if (other == pi) return;
        filter_pool(other, [&](std::uint32_t i) {
          return plane_distance(c.plane.coefficients, i) <= params.distance &&
                 inside_convex(c.plane.hull, frame.to_plane(cloud.points[i].cast<double>()), 0.0);
        });
      });
      found.push_back(std::move(c));
    }
  }
  label_planes(cloud, found, params, up, report);
  for (auto& c : found) set.planes.push_back(std::move(c.plane));
  if (params.half_density_ends) {
    // Horizontal surfaces end, along the room's two directions, where their top face's density
    // halves. Along the walls' directions, not the normal sphere's axes: a cut a few tenths of
    // a degree off a 2.5 m counter's edge leaves a corner a centimetre past it.
    const auto [e0, e1] = set.room_directions();
    report.face_ends.assign(found.size(), 0);
    for (std::size_t k = 0; k < found.size(); ++k) {
      const auto& face = found[k].face;
      if (face.size() < 3) continue;
      Plane& plane = set.planes[k];
      const PlaneFrame frame = plane.frame(up);
      std::array<std::pair<double, double>, 2> ends;
      for (int a = 0; a < 2; ++a) {
        std::vector<std::pair<double, double>> along;
        along.reserve(face.size());
        for (std::size_t j = 0; j < face.size(); ++j) along.emplace_back((a == 0 ? e0 : e1).dot(frame.from_plane(face[j])), found[k].face_weight[j]);
        ends[std::size_t(a)] = half_density_ends(std::move(along));
      }
      // An end at a face ends there: its own edge face below the top, else a wall or a tall
      // block's side rising above it (outline_ends.hpp).
      std::array<std::array<bool, 2>, 2> at_face{};
      if (params.edge_face_depth > 0 && plane.label != Label::Floor && found[k].facing_up) {
        const auto found_ends = ends;
        for (int a = 0; a < 2; ++a)
          for (int side = 0; side < 2; ++side) {
            SurfaceEnd at;
            at.up = up, at.direction = a == 0 ? e0 : e1, at.other = a == 0 ? e1 : e0;
            at.height = found[k].height, at.outward = side ? 1.0 : -1.0;
            at.end = side ? found_ends[std::size_t(a)].second : found_ends[std::size_t(a)].first;
            at.across = found_ends[std::size_t(1 - a)];
            double face_at = edge_face_end(cloud, at, params.edge_face_depth);
            if (std::isnan(face_at)) face_at = wall_face_end(cloud, at, set.planes, params.outline_band);
            if (std::isnan(face_at)) continue;
            (side ? ends[std::size_t(a)].second : ends[std::size_t(a)].first) = face_at;
            at_face[std::size_t(a)][std::size_t(side)] = true;
            ++report.face_ends[k];
          }
      }
      std::vector<Eigen::Vector2d> inside;
      for (const auto& q : face) {
        const Eigen::Vector3d w = frame.from_plane(q);
        const double s0 = e0.dot(w), s1 = e1.dot(w);
        if (s0 >= ends[0].first && s0 <= ends[0].second && s1 >= ends[1].first && s1 <= ends[1].second) inside.push_back(q);
      }
      if (inside.size() < 3) continue;
      // Out to a face past the last top points: the points near the last moved onto it.
      const std::size_t top_points = inside.size();
      for (int a = 0; a < 2; ++a)
        for (int side = 0; side < 2; ++side) {
          if (!at_face[std::size_t(a)][std::size_t(side)]) continue;
          const Eigen::Vector3d& direction = a == 0 ? e0 : e1;
          const double end = side ? ends[std::size_t(a)].second : ends[std::size_t(a)].first, outward = side ? 1.0 : -1.0;
          double last = -1e9;
          for (std::size_t j = 0; j < top_points; ++j) last = std::max(last, outward * direction.dot(frame.from_plane(inside[j])));
          for (std::size_t j = 0; j < top_points; ++j) {
            const Eigen::Vector3d w = frame.from_plane(inside[j]);
            if (outward * direction.dot(w) >= last - kFaceReach) inside.push_back(frame.to_plane(w + direction * (end - direction.dot(w))));
          }
        }
      plane.hull = convex_hull(std::move(inside));
      plane.area = polygon_area(plane.hull);
    }
  }
  return set;
}

}  // namespace semap::planes
