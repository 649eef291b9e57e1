#pragma once
// Feature SLAM over the drive (Trevor, Rogers, Christensen III): wall lines of every 2D laser
// scan associated with line landmarks, and a factor graph of odometry and line measurements
// over the whole trajectory solved with Ceres. Full SLAM: every pose stays a variable and every
// global solve moves all of them (and the landmarks), nothing is marginalised or filtered.
#include <string>
#include <vector>

#include "lines.hpp"

namespace semap::slam {

struct Pose2d {
  double x = 0, y = 0, yaw = 0;  // m, m, rad: the robot's base in the map
};

struct SlamParams {
  // Odometry's noise model: standard deviations per step, from the distance driven and the turn.
  double odometry_trans_sigma = 0.02;  // m per m driven
  double odometry_rot_sigma = 0.02;    // rad per rad turned
  double odometry_rot_per_m = 0.01;    // rad per m driven
  double odometry_min_xy = 0.002;      // m, at least (a step without motion still has some)
  double odometry_min_yaw = 0.002;     // rad
  double line_angle_sigma = 0.5 * 3.14159265358979 / 180;  // rad, a line measurement's angle
  double line_distance_sigma = 0.01;                         // m, and its distance
  double huber = 2.0;                  // sigmas: line measurements beyond this weigh linearly (a wrong match is outvoted)
  double gate_angle = 5 * 3.14159265358979 / 180;  // rad: a line matches a landmark this close in angle...
  double gate_distance = 0.15;         // m: ...and in distance...
  double gate_overlap = 0.5;           // m: ...and its segment within this of the landmark's extent
  double merge_angle = 2 * 3.14159265358979 / 180;  // landmarks this alike (and overlapping) after a solve are one wall
  double merge_distance = 0.05;        // m
  int optimise_every = 50;             // samples between global solves (and one at the end)
  int max_iterations = 50;             // Ceres iterations per global solve
};

// A wall line in the map: n(angle) . p = distance; the part of it seen, lo..hi along (-sin, cos).
struct Landmark {
  double angle = 0, distance = 0;
  double lo = 0, hi = 0;
  int observations = 0;
};

struct Observation {
  std::size_t sample = 0, landmark = 0;
  LineFeature line;      // in the base frame of the sample
  bool flipped = false;  // the robot sees the landmark's line from the side its normal points away from
};

struct SlamResult {
  std::vector<Pose2d> trajectory;  // one per sample
  std::vector<Landmark> landmarks;
  std::vector<Observation> observations;
  int global_solves = 0;
  int merged_landmarks = 0;
  bool solved = true;      // every global solve gave a usable solution
  std::string report;      // the last global solve's summary line
};

// `features[k]` are the lines of sample k in its base frame; odometry[0] anchors the map.
SlamResult run_slam(const std::vector<Pose2d>& odometry, const std::vector<std::vector<LineFeature>>& features, const SlamParams& params);

// The line `feature` of a robot at `pose`, in the map frame (normal form, distance >= 0).
Landmark line_in_map(const LineFeature& feature, const Pose2d& pose);

double wrap_angle(double angle);

// A point of the base frame at `pose` in the map frame.
Eigen::Vector2d to_map(const Pose2d& pose, const Eigen::Vector2d& p);

}  // namespace semap::slam
