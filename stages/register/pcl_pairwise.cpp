// PCL's registration methods behind the one pairwise interface (pairwise.hpp). Kept in one file
// so that only it pays PCL's compile time. PCL's ICP classes run single-threaded; the stage
// runs independent pairs in parallel instead.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include "pairwise.hpp"
#include "semap/common/error.hpp"

namespace semap::register_scans {

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr to_xyz(const PointCloud& cloud) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (p.allFinite()) out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return out;
}

pcl::PointCloud<pcl::PointNormal>::Ptr to_point_normal(const PointCloud& cloud) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  out->reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite() || !cloud.normals[i].allFinite()) continue;
    pcl::PointNormal p;
    p.getVector3fMap() = cloud.points[i];
    p.getNormalVector3fMap() = cloud.normals[i];
    p.curvature = cloud.curvature.empty() ? 0.f : cloud.curvature[i];
    out->push_back(p);
  }
  return out;
}

// The coarse-to-fine schedule through repeated align() calls, each from the last result: five
// iterations per distance as planar ICP halves its distance every five, the rest at the last.
template <class Registration>
PairResult run_schedule(Registration& registration, const Eigen::Isometry3d& initial, const PlanarIcpParams& params) {
  using Cloud = typename Registration::PointCloudSource;
  // Per iteration: translation below 0.1 mm (PCL squares it), rotation below 1e-5 rad (a cosine).
  registration.setTransformationEpsilon(params.converged_translation * params.converged_translation);
  registration.setTransformationRotationEpsilon(std::cos(params.converged_rotation));
  PairResult result;
  Eigen::Matrix4f guess = initial.matrix().cast<float>();
  const auto distances = distance_schedule(params);
  int left = params.max_iterations;
  Cloud aligned;
  bool converged = false;
  for (std::size_t stage = 0; stage < distances.size() && left > 0; ++stage) {
    const bool last = stage + 1 == distances.size();
    const int iterations = last ? left : std::min(left, 5);
    registration.setMaxCorrespondenceDistance(distances[stage]);
    registration.setMaximumIterations(iterations);
    registration.align(aligned, guess);
    left -= iterations;
    result.iterations += iterations;
    converged = registration.hasConverged();
    if (!converged) break;  // too few correspondences: PCL keeps the guess
    guess = registration.getFinalTransformation();
  }
  // PCL counts reaching the iteration limit as convergence; align_pair adds the check every
  // method gets (enough of the source within the overlap radius).
  result.converged = converged;
  result.target_from_source.matrix() = guess.cast<double>();
  // Re-orthonormalise: float products drift from a rotation.
  const Eigen::Quaterniond q(result.target_from_source.linear());
  result.target_from_source.linear() = q.normalized().toRotationMatrix();
  return result;
}

}  // namespace

PairResult pcl_align(Method method, const PointCloud& target, const PointCloud& source, const Eigen::Isometry3d& initial,
                     const PlanarIcpParams& params) {
  PairResult empty;
  empty.target_from_source = initial;
  if (target.empty() || source.empty()) return empty;
  switch (method) {
    case Method::icp: {
      pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
      icp.setInputTarget(to_xyz(target));
      icp.setInputSource(to_xyz(source));
      return run_schedule(icp, initial, params);
    }
    case Method::point_to_plane: {
      if (!target.has_normals() || !source.has_normals()) throw InternalError("point_to_plane needs normals");
      pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
      icp.setInputTarget(to_point_normal(target));
      icp.setInputSource(to_point_normal(source));
      return run_schedule(icp, initial, params);
    }
    case Method::gicp: {
      pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
      gicp.setInputTarget(to_xyz(target));
      gicp.setInputSource(to_xyz(source));
      return run_schedule(gicp, initial, params);
    }
    case Method::planar_icp: break;
  }
  throw InternalError("pcl_align called for " + method_name(method));
}

}  // namespace semap::register_scans
