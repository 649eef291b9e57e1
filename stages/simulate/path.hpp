#pragma once
// The robot's drive between scan poses, as Trevor et al.'s SLAM sees it: a collision-free
// path through the scan poses in order, a 2D base-laser scan every few centimetres or degrees
// of motion, and wheel odometry that drifts (noise proportional to the motion, integrated).
#include <cstdint>
#include <vector>

#include "poses.hpp"
#include "raycaster.hpp"

namespace semap::simulate {

struct PathParams {
  int beams = 1081;                     // base laser (Hokuyo UTM-30LX on the PR2's base)
  double fov_deg = 270.0;
  double max_range = 30.0;              // m
  double range_sigma = 0.01;            // m
  Eigen::Vector3d laser = Eigen::Vector3d(0.275, 0.0, 0.30);  // in the base frame, m
  double scan_every_m = 0.1;            // a scan per this much travel...
  double scan_every_rad = 0.17;         // ...or this much turning
  double clearance = 0.35;              // m, robot radius kept free along the path
  double odometry_trans_noise = 0.02;   // standard deviation per metre driven (fraction)
  double odometry_rot_noise = 0.02;     // rad per rad turned
  double odometry_rot_per_m = 0.01;     // rad per metre driven
};

struct PathSample {
  Pose2 truth, odometry;
  std::vector<float> ranges;  // per beam, NaN where nothing returned
};

struct DrivenPath {
  std::vector<PathSample> samples;
  std::vector<std::int64_t> scan_sample;  // for each scan pose, the sample taken there
};

// `seed`: the dataset's (the drive's noise is a stream of its own), so the drive through the
// first k poses is the start of the drive through more.
DrivenPath drive_through(const Scene& scene, const RayCaster& caster, const std::vector<Pose2>& scan_poses, const PathParams& params,
                         std::uint64_t seed);

}  // namespace semap::simulate
