#pragma once
// Blodow et al.'s registration variant (IV-A): roll, pitch and height of the robot are taken as
// exact, so a scan is aligned to another by x, y and yaw only, from correspondences that lie in
// the same height band and have similar curvature (the authors' code: |dz| < 1 cm,
// |dcurvature| < 0.01). Coarse to fine: the correspondence distance shrinks from a start value
// to the overlap radius (10 cm). Each step minimises point-to-plane distances in the plane
// (target normals' horizontal part; point to point where the target has no normals). Optional:
// correspondences with normals too far apart dropped, and a direction the normals hardly
// support held at the guess (degenerate scenes: walls along one direction only).
// Nearest neighbours by nanoflann, in parallel with TBB. One of the pairwise methods of
// pairwise.hpp.
#include <Eigen/Geometry>
#include <cstddef>

#include "semap/common/kdtree.hpp"
#include "semap/common/pointcloud.hpp"

namespace semap::register_scans {

struct PlanarIcpParams {
  double start_distance = 0.5;     // m, correspondence distance of the first iterations
  double overlap_radius = 0.10;    // m, the final correspondence distance (the paper's r)
  double height_band = 0.01;       // m, |dz| of a correspondence
  double curvature_band = 0.01;    // |dcurvature| of a correspondence (when both clouds have curvature)
  double max_normal_angle_deg = 180;  // between a correspondence's normals (when both clouds have them); 180 = no test
  double min_constraint_ratio = 0;  // a horizontal direction supported less than this share of the best one keeps its guess; 0 = off
  int max_iterations = 100;
  double converged_translation = 1e-4;  // m per iteration
  double converged_rotation = 1e-5;     // rad per iteration
  std::size_t min_correspondences = 30;
  bool yaw_only = false;  // turns in place: only the heading is estimated (x, y held)
};

struct PairResult {
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();
  int iterations = 0;
  std::size_t correspondences = 0;  // in the last iteration (planar ICP)
  bool converged = false;
  // Measured alike for every method after it stopped (alignment_quality in pairwise.hpp):
  double fitness = 0;               // share of source points within the overlap radius of the target
  double inlier_rmse = 0;           // m, over those points
};

// Aligns `source` to `target` starting from `initial` (target from source). Only x, y and yaw of
// `initial` are changed. Both clouds in metres with z up. `target_tree`, when given, is a tree
// over target.points (scans aligned many times build theirs once).
PairResult planar_icp(const PointCloud& target, const PointCloud& source, const Eigen::Isometry3d& initial,
                      const PlanarIcpParams& params, const KdTree* target_tree = nullptr);

// The rigid motion in the plane (x, y, yaw) that best maps `from` onto `to` in least squares.
Eigen::Isometry3d fit_planar_motion(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to);

}  // namespace semap::register_scans
