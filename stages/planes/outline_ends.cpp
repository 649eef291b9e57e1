#include "outline_ends.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "semap/common/geometry.hpp"

namespace semap::planes {
namespace {

constexpr double kBin = 0.05, kMinCovered = 0.5;  // a face seen along half an edge's 5 cm bins at least

}  // namespace

// Where a horizontal surface ends along one direction: where its points' density has fallen
// to half its level inside. Range noise runs along the beams, which cross a surface's edges
// nearly horizontally, so an edge's points spread about 2 cm past it (1 cm noise at 1 m from a
// laser 0.3 m above the top); a symmetric blur of a step keeps its half level at the step.
// `along` holds the points' coordinates and the measured points each stands for (a sampled
// map's counts: the density of the first points alone is flat up to the last voxel a stray
// point reached); an end that is no blurred step (a turned table's corner, too few points)
// stays at the extreme point.
std::pair<double, double> half_density_ends(std::vector<std::pair<double, double>> along) {
  // The density at a position: the points within a 2 cm window around it (wide enough to
  // smooth over scan lines and sampling, narrow beside the spread), looked at every 2.5 mm.
  constexpr double kWindow = 0.02, kStep = 0.0025, kPlateauFrom = 0.03, kPlateauTo = 0.13, kLongestTail = 0.025;
  constexpr double kMinPlateau = 16;  // points per window for the level to mean anything
  constexpr double kNoiseFloor = 0.125;  // of the level: below it, stray points, not the step
  std::sort(along.begin(), along.end());
  std::vector<double> position(along.size()), weight_before(along.size() + 1, 0.0);
  for (std::size_t i = 0; i < along.size(); ++i) position[i] = along[i].first, weight_before[i + 1] = weight_before[i] + along[i].second;
  const double lo = position.front(), hi = position.back();
  if (hi - lo < 2 * kPlateauTo) return {lo, hi};
  auto density = [&](double at) {
    const auto from = std::lower_bound(position.begin(), position.end(), at - kWindow / 2) - position.begin();
    const auto to = std::upper_bound(position.begin(), position.end(), at + kWindow / 2) - position.begin();
    return weight_before[std::size_t(to)] - weight_before[std::size_t(from)];
  };
  // Distance in from the extreme at which the density halves, or 0.
  auto inset = [&](double extreme, double inward) {
    std::vector<double> plateau;
    for (double d = kPlateauFrom; d <= kPlateauTo; d += kStep) plateau.push_back(density(extreme + inward * d));
    std::nth_element(plateau.begin(), plateau.begin() + std::ptrdiff_t(plateau.size() / 2), plateau.end());
    const double level = plateau[plateau.size() / 2];
    if (level < kMinPlateau) return 0.0;
    // The blurred step starts where the density leaves the noise floor: a lone stray point a
    // few centimetres out (seed 0's table: one of weight 1, 1.5 cm past the rest) must not use
    // up the step's length.
    double from = 0;
    while (density(extreme + inward * from) < level * kNoiseFloor)
      if ((from += kStep) >= kPlateauFrom) return 0.0;
    double before = density(extreme);
    if (before >= level / 2) return 0.0;
    for (double d = kStep; d <= from + kLongestTail + 1e-9; d += kStep) {
      const double now = density(extreme + inward * d);
      if (now >= level / 2) return d - kStep * (now - level / 2) / std::max(now - before, 1e-9);
      before = now;
    }
    return 0.0;  // no blurred step: the extreme stays
  };
  return {lo + inset(lo, 1.0), hi - inset(hi, -1.0)};
}

double edge_face_end(const PointCloud& cloud, const SurfaceEnd& at, double depth) {
  constexpr double kInside = 0.03, kOutside = 0.06;  // m: the face this far in from the top's end, or out past it
  constexpr double kBelowFrom = 0.005;               // m: under the top's own noise band
  const double cos_facing = std::cos(30 * M_PI / 180);
  auto across = at.across;
  across.first += kBin, across.second -= kBin;  // corners: both edges' faces meet there
  if (across.second - across.first < 2 * kBin || !cloud.has_normals()) return NAN;
  std::vector<std::pair<double, double>> face;  // offset past the end, weight
  std::set<long> bins;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    const double below = at.height - at.up.dot(p);
    if (below < kBelowFrom || below > depth) continue;
    const double past = at.outward * (at.direction.dot(p) - at.end), side = at.other.dot(p);
    if (past < -kInside || past > kOutside || side < across.first || side > across.second) continue;
    const Eigen::Vector3d n = cloud.normals[i].cast<double>();
    if (!n.allFinite() || at.outward * at.direction.dot(n) < cos_facing) continue;
    face.emplace_back(past, measured_points(cloud, i));
    bins.insert(long(std::floor((side - across.first) / kBin)));
  }
  if (double(bins.size()) < kMinCovered * std::ceil((across.second - across.first) / kBin)) return NAN;
  std::sort(face.begin(), face.end());
  double total = 0, sum = 0;
  for (const auto& f : face) total += f.second;
  for (const auto& f : face)
    if ((sum += f.second) >= total / 2) return at.end + at.outward * f.first;
  return NAN;
}

double wall_face_end(const PointCloud& cloud, const SurfaceEnd& at, const std::vector<Plane>& planes, double band) {
  constexpr double kInside = 0.03, kReach = 0.20;        // m: the face this far in from the top's end, or out past it
  constexpr double kRisesAbove = 0.10, kReachesDown = 0.02;  // m: from the top's height or below it to this far above
  constexpr double kOffFace = 0.015;  // m: points this close to the face may be the face's own
  constexpr double kNearGap = 0.005;  // m: a narrower gap needs no filling
  // Measured on eight maps: 0.33 to 4.8 up to a wall or a tall block's side the top reaches
  // (0.33, 0.46 and 0.49 beside a refrigerator, whose corner the laser sees past at a grazing
  // angle), 0.02 to 0.17 past a free end 5 cm off a wall.
  constexpr double kMinFill = 0.25;
  const double cos_facing = std::cos(10 * M_PI / 180);
  const double length = at.across.second - at.across.first, middle = (at.across.first + at.across.second) / 2;
  double face = NAN;  // past the end: the nearest such plane's
  for (const auto& plane : planes) {
    if (plane.axis == 2 || plane.hull.size() < 3) continue;
    const Eigen::Vector3d n = plane.coefficients.head<3>();
    if (at.outward * n.dot(at.direction) > -cos_facing) continue;  // it must face back in across the end
    const PlaneFrame frame = plane.frame(at.up);
    double bottom = 1e9, top = -1e9, lo = 1e9, hi = -1e9;
    for (const auto& q : plane.hull) {
      const Eigen::Vector3d w = frame.from_plane(q);
      bottom = std::min(bottom, at.up.dot(w)), top = std::max(top, at.up.dot(w));
      lo = std::min(lo, at.other.dot(w)), hi = std::max(hi, at.other.dot(w));
    }
    if (bottom > at.height + kReachesDown || top < at.height + kRisesAbove) continue;
    if (std::min(hi, at.across.second) - std::max(lo, at.across.first) < kMinCovered * length) continue;
    // Its offset along the direction at the edge's middle and the top's height.
    const double offset = -(plane.coefficients[3] + middle * n.dot(at.other) + at.height * n.dot(at.up)) / n.dot(at.direction);
    const double past = at.outward * (offset - at.end);
    if (past >= -kInside && past <= kReach && (std::isnan(face) || past < face)) face = past;
  }
  if (std::isnan(face)) return NAN;
  // The top reaches it: its points within `band` of its height (whatever their normals: in a
  // corner they tilt towards the wall) fill the gap to the face by a quarter at least of the
  // strip as deep inside the end (past a free end lie only the few that range noise spreads).
  const double gap = face - kOffFace;
  if (gap > kNearGap) {
    double in_gap = 0, inside = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d p = cloud.points[i].cast<double>();
      if (std::abs(at.up.dot(p) - at.height) > band) continue;
      const double past = at.outward * (at.direction.dot(p) - at.end), side = at.other.dot(p);
      if (side < at.across.first || side > at.across.second || past < -gap || past > gap) continue;
      (past >= 0 ? in_gap : inside) += measured_points(cloud, i);
    }
    if (in_gap < kMinFill * inside) return NAN;
  }
  return at.end + at.outward * face;
}

}  // namespace semap::planes
