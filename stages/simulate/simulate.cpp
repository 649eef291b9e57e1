#include "simulate.hpp"

#include <cmath>

#include "semap/common/random.hpp"

namespace semap::simulate {

Eigen::Isometry3d calibration_error(double pixels, double focal_length, std::uint64_t seed) {
  Rng rng(stream_seed(seed, 0xca1b));
  Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
  axis.normalize();
  // A rotation by pixels / f moves a point at any depth by `pixels` on the image; the 5 m of the
  // paper's statement matters only for translation, which we leave exact.
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(pixels / focal_length, axis).toRotationMatrix();
  return t;
}

PointCloud merge_sweeps(const SimulatedScan& scan, bool true_turns) {
  PointCloud cloud;
  for (std::size_t k = 0; k < scan.sweeps.size(); ++k) {
    const Eigen::Isometry3d& scan_from_sweep = true_turns ? scan.true_base_from_sweep[k] : scan.base_from_sweep[k];
    for (const auto& p : scan.sweeps[k].points) {
      cloud.points.push_back((scan_from_sweep * p.cast<double>()).cast<float>());
      cloud.flags.push_back(std::uint32_t(k) << kFlagSweepShift);
    }
  }
  cloud.width = std::uint32_t(cloud.size());
  return cloud;
}

SimulatedScan simulate_scan(const RayCaster& caster, const Pose2& true_pose, const ScanParams& p,
                            const Eigen::Isometry3d& calibration, std::uint64_t seed, int scan_index) {
  Rng rng(stream_seed(seed, 0x5ca9, std::uint64_t(scan_index)));
  SimulatedScan scan;
  scan.true_pose = true_pose;
  scan.odometry = {true_pose.x + rng.normal(0, p.odometry_sigma_xy), true_pose.y + rng.normal(0, p.odometry_sigma_xy),
                   true_pose.yaw + rng.normal(0, p.odometry_sigma_yaw_deg * M_PI / 180)};
  const Eigen::Isometry3d world_from_base = to_isometry(true_pose);
  const int sweeps = std::max(1, p.laser.sweeps);
  for (int k = 0; k < sweeps; ++k) {
    const double commanded = 2 * M_PI * k / sweeps;
    const double actual = commanded + (k == 0 ? 0.0 : rng.normal(0, p.turn_sigma_deg * M_PI / 180));
    Eigen::Isometry3d commanded_turn = Eigen::Isometry3d::Identity(), actual_turn = Eigen::Isometry3d::Identity();
    commanded_turn.linear() = Eigen::AngleAxisd(commanded, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    actual_turn.linear() = Eigen::AngleAxisd(actual, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    scan.base_from_sweep.push_back(commanded_turn);
    scan.true_base_from_sweep.push_back(actual_turn);
    const Eigen::Isometry3d world_from_sweep = world_from_base * actual_turn;
    scan.sweeps.push_back(laser_sweep(caster, world_from_sweep, p.laser, stream_seed(seed, std::uint64_t(scan_index), std::uint64_t(k), 1)));
    if (!p.images) continue;
    for (double pan : p.camera.pans_deg) {
      for (double tilt : p.camera.tilts_deg) {
        SimulatedImage image;
        image.sweep = k;
        image.pan_deg = pan;
        image.tilt_deg = tilt;
        image.true_base_from_camera = camera_pose(p.camera, pan, tilt);
        image.base_from_camera = image.true_base_from_camera * calibration.inverse();
        image.rgb = render(caster, world_from_sweep * image.true_base_from_camera, p.camera,
                           stream_seed(seed, std::uint64_t(scan_index), std::uint64_t(k), 2 + scan.images.size()));
        scan.images.push_back(std::move(image));
      }
    }
  }
  return scan;
}

}  // namespace semap::simulate
