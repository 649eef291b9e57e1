#pragma once
// Interaction episodes (Blodow et al. V-C): the robot stands in front of a front, scans, pulls
// its handle with Algorithm 1 against the simulated mechanism, and scans again. The
// controller does not know the joint: it only sees where the gripper ended up, extrapolates
// the next pose from the motion so far, and stops when the Cartesian error passes a threshold
// (the joint limit, or the reach of the arm) or the grasp slips.
#include <cstdint>
#include <optional>
#include <vector>

#include "poses.hpp"
#include "scene.hpp"

namespace semap::simulate {

struct PullParams {
  double step = 0.05;             // m, extrapolation of the next commanded pose (the paper: +5 cm)
  double error_threshold = 0.03;  // m, Cartesian error that ends the pull
  double sample_spacing = 0.01;   // m, gripper poses recorded along the motion
  double position_sigma = 0.002;  // m, noise of the recorded gripper positions
  double slip_probability = 0.0;  // per step: the grasp slips and the pull ends
  double max_opening_rad = 1.75;  // continuous joints (fridge doors) are stopped here
  int max_steps = 200;
};

struct PullResult {
  std::vector<Eigen::Vector3d> trajectory;  // recorded gripper positions, world frame
  double final_value = 0;                   // the joint's value when the pull ended
  bool slipped = false;
  int steps = 0;
};

// Pulls `grasp` (a world point on the link moved by `joint`) starting along `initial_direction`.
// The scene's joint value is left at the final value.
PullResult pull_with_algorithm1(Scene& scene, int joint, const Eigen::Vector3d& grasp, const Eigen::Vector3d& initial_direction,
                                const PullParams& params, std::uint64_t seed);

// Where the robot stands to open a front: `distance` in front of the handle along the opening
// direction, facing it.
Pose2 standpoint_for(const Eigen::Vector3d& handle, const Eigen::Vector3d& opening_direction, double distance);

// Where the robot can stand to pull a handle: `standoff` in front of it when it fits there and
// can drive there (`reachable`: reachable_from over a clearance mask of `grid`); else the nearest
// of the poses sideways (up to 45 cm) and farther (up to 45 cm), each facing the handle. Empty if none.
std::optional<Pose2> find_standpoint(const FloorGrid& grid, const std::vector<std::uint8_t>& reachable,
                                     const Eigen::Vector3d& handle, const Eigen::Vector3d& opening_direction,
                                     double standoff);

// The direction the grasp point moves when the joint starts to open (unit).
Eigen::Vector3d opening_direction(const Scene& scene, int joint, int link, const Eigen::Vector3d& grasp);

}  // namespace semap::simulate
