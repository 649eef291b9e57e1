#include "episodes.hpp"

#include <cmath>

#include "semap/common/random.hpp"

namespace semap::simulate {
namespace {

// The grasped point when the joint has `value`, everything else as it is.
Eigen::Vector3d point_at(Scene& scene, int joint, int link, const Eigen::Vector3d& local, double value) {
  scene.joints[joint].value = value;
  return scene.world_from_link()[link] * local;
}

double upper_limit(const Joint& j, const PullParams& p) {
  return j.type == JointType::Continuous ? std::min(j.upper, p.max_opening_rad) : j.upper;
}

// The mechanism's answer to a commanded gripper position: the joint value whose grasp point is
// nearest to it (a compliant arm lets the mechanism choose), found by a coarse scan and refined
// by golden-section search.
double nearest_value(Scene& scene, int joint, int link, const Eigen::Vector3d& local, const Eigen::Vector3d& target, double lo, double hi) {
  const int samples = 64;
  double best = lo, best_d = 1e300;
  for (int i = 0; i <= samples; ++i) {
    const double v = lo + (hi - lo) * i / samples;
    const double d = (point_at(scene, joint, link, local, v) - target).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = v;
    }
  }
  double a = std::max(lo, best - (hi - lo) / samples), b = std::min(hi, best + (hi - lo) / samples);
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 40; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if ((point_at(scene, joint, link, local, c) - target).squaredNorm() < (point_at(scene, joint, link, local, d) - target).squaredNorm()) b = d;
    else a = c;
  }
  return (a + b) / 2;
}

}  // namespace

Eigen::Vector3d opening_direction(const Scene& scene, int joint, int link, const Eigen::Vector3d& grasp) {
  Scene copy = scene;
  const Eigen::Vector3d local = copy.world_from_link()[link].inverse() * grasp;
  const double v = copy.joints[joint].value;
  const Eigen::Vector3d a = point_at(copy, joint, link, local, v), b = point_at(copy, joint, link, local, v + 1e-4);
  return (b - a).normalized();
}

Pose2 standpoint_for(const Eigen::Vector3d& handle, const Eigen::Vector3d& opening, double distance) {
  Eigen::Vector2d d = opening.head<2>();
  if (d.norm() < 1e-6) d = Eigen::Vector2d(1, 0);  // a front opening straight up or down: stand anywhere
  d.normalize();
  const Eigen::Vector2d at = handle.head<2>() + distance * d;
  return {at.x(), at.y(), std::atan2(-d.y(), -d.x())};
}

std::optional<Pose2> find_standpoint(const FloorGrid& grid, const std::vector<std::uint8_t>& reachable,
                                     const Eigen::Vector3d& handle, const Eigen::Vector3d& opening, double standoff) {
  Eigen::Vector2d out = opening.head<2>();
  if (out.norm() < 1e-6) out = Eigen::Vector2d(1, 0);
  out.normalize();
  const Eigen::Vector2d side(-out.y(), out.x());
  // Nearest to the standard standoff first: the arm reaches a handle best from straight ahead.
  std::vector<std::pair<double, Eigen::Vector2d>> candidates;
  for (const double farther : {0.0, 0.15, 0.3, 0.45})
    for (const double sideways : {0.0, -0.15, 0.15, -0.3, 0.3, -0.45, 0.45})
      candidates.emplace_back(std::hypot(farther, sideways),
                              handle.head<2>() + (standoff + farther) * out + sideways * side);
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [cost, at] : candidates) {
    if (!grid.holds(reachable, at)) continue;
    const Eigen::Vector2d facing = handle.head<2>() - at;
    return Pose2{at.x(), at.y(), std::atan2(facing.y(), facing.x())};
  }
  return std::nullopt;
}

PullResult pull_with_algorithm1(Scene& scene, int joint, const Eigen::Vector3d& grasp, const Eigen::Vector3d& initial_direction,
                                const PullParams& p, std::uint64_t seed) {
  Rng rng(seed);
  const int link = scene.joints[joint].child;
  const Eigen::Vector3d local = scene.world_from_link()[link].inverse() * grasp;
  const double lo = scene.joints[joint].value, hi = upper_limit(scene.joints[joint], p);
  PullResult result;
  double value = lo;
  Eigen::Vector3d current = grasp, previous = grasp;
  auto record = [&](double from, double to) {
    // Samples every `sample_spacing` along the mechanism's own path from one pose to the next.
    const double length = (point_at(scene, joint, link, local, to) - point_at(scene, joint, link, local, from)).norm();
    const int pieces = std::max(1, int(std::ceil(length / p.sample_spacing)));
    for (int k = 1; k <= pieces; ++k) {
      const Eigen::Vector3d x = point_at(scene, joint, link, local, from + (to - from) * k / pieces);
      result.trajectory.push_back(x + Eigen::Vector3d(rng.normal(0, p.position_sigma), rng.normal(0, p.position_sigma), rng.normal(0, p.position_sigma)));
    }
  };
  result.trajectory.push_back(grasp);
  for (int step = 0; step < p.max_steps; ++step) {
    // Algorithm 1: the next pose extrapolates the motion so far by +5 cm.
    Eigen::Vector3d direction = (current - previous).norm() > 1e-6 ? Eigen::Vector3d((current - previous).normalized()) : initial_direction;
    const Eigen::Vector3d commanded = current + p.step * direction;
    const double next = nearest_value(scene, joint, link, local, commanded, value, hi);
    const Eigen::Vector3d reached = point_at(scene, joint, link, local, next);
    result.steps = step + 1;
    if (rng.uniform() < p.slip_probability) {
      result.slipped = true;
      break;
    }
    if ((commanded - reached).norm() > p.error_threshold) break;  // blocked: the joint limit, or not a joint we can follow
    record(value, next);
    previous = current;
    current = reached;
    value = next;
  }
  scene.joints[joint].value = value;
  result.final_value = value;
  return result;
}

}  // namespace semap::simulate
