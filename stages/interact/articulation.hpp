#pragma once
// Articulation models from a gripper trajectory (Blodow et al. V-C, model selection as Sturm
// et al. 2011): a rigid, a prismatic (line) and a revolute (circle) model fitted robustly to the
// recorded positions, the one with the lowest BIC chosen (k = 6, 8, 9 parameters).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace semap::interact {

enum class JointType { NotArticulated, Rigid, Prismatic, Revolute };
std::string to_string(JointType type);

struct ModelFit {
  bool valid = false;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // prismatic: the first position on the line; revolute: the centre (on the hinge)
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();    // prismatic: opening direction; revolute: hinge axis, right-handed with the motion
  double radius = 0;                                 // revolute
  double range = 0;                                  // m (prismatic) or rad (revolute): from the first to the last position
  double rms = 0;                                    // m, over the inliers
  std::size_t inliers = 0;
  double bic = 0;
};

struct Articulation {
  JointType type = JointType::NotArticulated;
  std::string why;  // for NotArticulated: what was wrong with the trajectory
  ModelFit rigid, prismatic, revolute;
  const ModelFit& chosen() const { return type == JointType::Revolute ? revolute : type == JointType::Prismatic ? prismatic : rigid; }
};

struct Params {
  double sigma = 0.01;           // m: position noise of the gripper (Sturm et al.: about 1 cm)
  double outlier_sigmas = 3.0;   // residuals beyond this many sigma are outliers (slips)
  int iterations = 500;          // RANSAC samples per model
  double min_motion = 0.02;      // m: a trajectory moving less than this did not articulate
  double min_decisive_motion = 0.10;  // m: shorter, a door's arc cannot be told from a drawer's line
  double max_radius = 1.0;            // m: larger circles are lines (kitchen fronts are at most 0.9 m wide)
};

// `positions` in any frame. The type is chosen on the positions at least sigma / 2 apart along
// the path (pauses do not vote), the chosen model's parameters fitted to all of them; the BICs
// are the spaced path's. The RANSAC's samples are fixed by the trajectory: `seed` is accepted for the stage
// interface and changes nothing. Never throws for bad trajectories: they come back
// NotArticulated with the reason.
Articulation fit_articulation(const std::vector<Eigen::Vector3d>& positions, const Params& params, std::uint64_t seed);

}  // namespace semap::interact
