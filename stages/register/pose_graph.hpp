#pragma once
// The global step of registration: a pose graph over all scans, solved with Ceres, so the map
// is consistent and not just chained. Poses are map-from-scan; each edge measures the pose of
// scan `to` in the frame of scan `from`, with standard deviations per degree of freedom.
// Planar graphs estimate x, y and yaw (height, roll and pitch held, as the planar methods hold
// them); spatial graphs estimate all six (translation and a unit quaternion per pose).
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace semap::register_scans {

struct PoseGraphEdge {
  std::size_t from = 0, to = 0;
  Eigen::Isometry3d from_T_to = Eigen::Isometry3d::Identity();
  double sigma_xy = 0.01;    // m
  double sigma_yaw = 0.005;  // rad
  double sigma_z = 0.01;     // m, spatial graphs only
  double sigma_tilt = 0.01;  // rad, roll and pitch, spatial graphs only
  bool robust = false;       // Cauchy loss: one bad pairwise result is outvoted, not obeyed
};

struct PoseGraphReport {
  bool solved = false;  // Ceres reported a usable solution
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  std::string message;  // Ceres' own summary line
};

// Optimises `poses` in place; poses[anchor] is held fixed (it defines the map frame).
PoseGraphReport optimise_pose_graph(std::vector<Eigen::Isometry3d>& poses, const std::vector<PoseGraphEdge>& edges,
                                    std::size_t anchor, bool planar);

}  // namespace semap::register_scans
