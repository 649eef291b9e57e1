#pragma once
// The pairwise registration methods behind `register.method`, one interface for all: align a
// source scan to a target scan from an initial guess (target from source) and say whether it
// converged. The paper's planar ICP is semap's own (planar_icp.hpp); the classic variants are
// PCL's, so the comparison is against the code researchers use:
//   icp             pcl::IterativeClosestPoint, 6-DoF point to point (the paper's baseline)
//   point_to_plane  pcl::IterativeClosestPointWithNormals (the scans' own normals)
//   gicp            pcl::GeneralizedIterativeClosestPoint (plane-to-plane, its own covariances)
// Every method gets the same coarse-to-fine schedule of correspondence distances (start
// distance halved down to the overlap radius), so they differ only in what they estimate.
#include <string>
#include <vector>

#include "planar_icp.hpp"

namespace semap::register_scans {

enum class Method { planar_icp, icp, point_to_plane, gicp };

const std::vector<std::string>& method_names();  // in the order of Method
Method parse_method(const std::string& name);    // InternalError for an unknown name
const std::string& method_name(Method method);
// The planar methods estimate x, y and yaw only; the others all six degrees of freedom.
inline bool is_planar(Method method) { return method == Method::planar_icp; }

struct PairwiseParams {
  Method method = Method::planar_icp;
  PlanarIcpParams icp;  // distances, bands and iterations (the bands are planar ICP's own)
  // A result counts as converged only if this share of the source lies within the overlap
  // radius of the target afterwards: the same test for every method, whatever its own says.
  double min_fitness = 0.2;
};

// `target_tree`, when given, is a tree over target.points, reused across calls.
PairResult align_pair(const PointCloud& target, const PointCloud& source, const Eigen::Isometry3d& initial,
                      const PairwiseParams& params, const KdTree* target_tree = nullptr);

// PCL's methods (pcl_pairwise.cpp, the only file of the stage that includes PCL).
PairResult pcl_align(Method method, const PointCloud& target, const PointCloud& source, const Eigen::Isometry3d& initial,
                     const PlanarIcpParams& params);

// The correspondence distances of the coarse-to-fine schedule, largest first.
std::vector<double> distance_schedule(const PlanarIcpParams& params);

struct AlignmentQuality {
  double fitness = 0;  // share of finite source points with a target point within `distance`
  double rmse = 0;     // m, over those points
};
// The same measure for every method (Open3D's fitness and inlier RMSE), so results compare.
AlignmentQuality alignment_quality(const KdTree& target, const PointCloud& source, const Eigen::Isometry3d& target_from_source,
                                   double distance);

}  // namespace semap::register_scans
