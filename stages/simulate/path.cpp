#include "path.hpp"

#include <cmath>
#include <limits>

#include "semap/common/error.hpp"
#include "semap/common/random.hpp"
#include "sensors.hpp"

namespace semap::simulate {
namespace {

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

std::vector<float> base_scan(const RayCaster& caster, const Pose2& pose, const PathParams& p, Rng& rng) {
  std::vector<float> ranges(std::size_t(p.beams), std::numeric_limits<float>::quiet_NaN());
  const Eigen::Isometry3d world_from_base = to_isometry(pose);
  const Eigen::Vector3f origin = (world_from_base * p.laser).cast<float>();
  const double step = p.beams > 1 ? p.fov_deg / (p.beams - 1) : 0.0;
  for (int b = 0; b < p.beams; ++b) {
    const double a = pose.yaw + (-p.fov_deg / 2 + step * b) * M_PI / 180;
    const double noise = rng.normal(0.0, p.range_sigma);
    Hit hit;
    if (caster.cast(origin, Eigen::Vector3f(float(std::cos(a)), float(std::sin(a)), 0.f), 0.f, float(p.max_range), hit))
      ranges[std::size_t(b)] = float(hit.distance + noise);
  }
  return ranges;
}

}  // namespace

DrivenPath drive_through(const Scene& scene, const RayCaster& caster, const std::vector<Pose2>& scan_poses, const PathParams& p,
                         std::uint64_t seed) {
  Rng rng(stream_seed(seed, 0xd71e));
  DrivenPath out;
  if (scan_poses.empty()) return out;
  const FloorGrid grid = floor_grid(scene);
  const auto mask = clearance_mask(grid, p.clearance);
  Pose2 truth = scan_poses.front(), odometry = scan_poses.front();
  // Odometry starts at the first pose's truth: its frame is the map frame.
  auto take = [&] { out.samples.push_back({truth, odometry, base_scan(caster, truth, p, rng)}); };
  // One motion increment in the robot's frame, with odometry noise drawn against it.
  auto move = [&](double forward, double turn) {
    truth.x += forward * std::cos(truth.yaw);
    truth.y += forward * std::sin(truth.yaw);
    truth.yaw = wrap(truth.yaw + turn);
    const double measured_forward = forward + rng.normal(0, p.odometry_trans_noise * std::abs(forward));
    const double measured_turn = turn + rng.normal(0, p.odometry_rot_noise * std::abs(turn) + p.odometry_rot_per_m * std::abs(forward));
    odometry.x += measured_forward * std::cos(odometry.yaw);
    odometry.y += measured_forward * std::sin(odometry.yaw);
    odometry.yaw = wrap(odometry.yaw + measured_turn);
  };
  auto rotate_to = [&](double yaw) {
    const double total = wrap(yaw - truth.yaw);
    const int steps = std::max(1, int(std::ceil(std::abs(total) / p.scan_every_rad)));
    for (int k = 0; k < steps; ++k) {
      move(0, total / steps);
      take();
    }
  };
  take();
  out.scan_sample.push_back(0);
  for (std::size_t i = 1; i < scan_poses.size(); ++i) {
    const auto path = plan_path(grid, mask, {truth.x, truth.y}, {scan_poses[i].x, scan_poses[i].y});
    if (path.empty()) throw InternalError("scan pose " + std::to_string(i) + " cannot be reached from the previous one");
    for (std::size_t w = 1; w < path.size(); ++w) {
      const Eigen::Vector2d d = path[w] - Eigen::Vector2d(truth.x, truth.y);
      if (d.norm() < 1e-9) continue;
      rotate_to(std::atan2(d.y(), d.x()));
      const int steps = std::max(1, int(std::ceil(d.norm() / p.scan_every_m)));
      // Drive along the true heading; exact arrival at the waypoint keeps truth on the plan.
      for (int k = 0; k < steps; ++k) {
        move(d.norm() / steps, 0);
        take();
      }
    }
    rotate_to(scan_poses[i].yaw);
    out.scan_sample.push_back(std::int64_t(out.samples.size() - 1));
  }
  return out;
}

}  // namespace semap::simulate
