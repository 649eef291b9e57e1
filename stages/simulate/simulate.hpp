#pragma once
// One scan pose as the PR2 records it: the robot stands at a (true) pose, turns in place for
// each laser sweep, takes colour images from several head poses per sweep, and reports an
// odometry estimate with noise. Truth (true poses, the link each point hit) is kept apart.
#include <cstdint>
#include <vector>

#include "poses.hpp"
#include "semap/common/pointcloud.hpp"
#include "raycaster.hpp"
#include "sensors.hpp"

namespace semap::simulate {

struct ScanParams {
  LaserParams laser;
  CameraParams camera;
  bool images = true;
  double odometry_sigma_xy = 0.05;        // m, error of the pose estimate given to the pipeline
  double odometry_sigma_yaw_deg = 2.0;
  double turn_sigma_deg = 0.5;            // error of each turn in place between sweeps
};

struct SimulatedImage {
  int sweep = 0;
  double pan_deg = 0, tilt_deg = 0;
  std::vector<std::uint8_t> rgb;             // width x height x 3
  Eigen::Isometry3d base_from_camera;        // what the pipeline is told (with calibration error)
  Eigen::Isometry3d true_base_from_camera;
};

struct SimulatedScan {
  Pose2 true_pose, odometry;
  std::vector<Sweep> sweeps;
  std::vector<Eigen::Isometry3d> base_from_sweep;       // odometry: the commanded turns
  std::vector<Eigen::Isometry3d> true_base_from_sweep;  // the turns that happened
  std::vector<SimulatedImage> images;
};

// `calibration` is the dataset's fixed camera calibration error (true-from-believed camera).
SimulatedScan simulate_scan(const RayCaster& caster, const Pose2& true_pose, const ScanParams& params,
                            const Eigen::Isometry3d& calibration, std::uint64_t seed, int scan_index);

// The sweeps of a scan merged into its scan frame, by the true turns or by the commanded ones
// (as the pipeline merges them), each point's sweep in flags bits 8-15. For tests and benchmarks
// that need a scan cloud without going through files.
PointCloud merge_sweeps(const SimulatedScan& scan, bool true_turns);

// The dataset's calibration error: a rotation whose re-projection error at 5 m is `pixels`.
Eigen::Isometry3d calibration_error(double pixels, double focal_length, std::uint64_t seed);

}  // namespace semap::simulate
