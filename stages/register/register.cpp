#include "register.hpp"

#include <cmath>
#include <map>
#include <tuple>

#include "semap/common/error.hpp"

namespace semap::register_scans {

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& transform) {
  PointCloud out = cloud;
  const Eigen::Isometry3f t = transform.cast<float>();
  for (auto& p : out.points) p = t * p;
  for (auto& n : out.normals) n = t.linear() * n;
  out.sensor_origin = t * cloud.sensor_origin;
  return out;
}

namespace {

// A voxel map: the first point to reach a voxel stays, so the map does not blur as it grows
// and its size is bounded by the surface area, not the number of scans.
class VoxelMap {
 public:
  explicit VoxelMap(double voxel) : voxel_(voxel) {}
  void add(const PointCloud& cloud) {
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3f& p = cloud.points[i];
      if (!p.allFinite()) continue;
      const auto key = std::make_tuple(std::int64_t(std::floor(p.x() / voxel_)), std::int64_t(std::floor(p.y() / voxel_)),
                                       std::int64_t(std::floor(p.z() / voxel_)));
      if (!occupied_.emplace(key, cloud_.size()).second) continue;
      cloud_.points.push_back(p);
      if (cloud.has_rgb()) cloud_.rgb.push_back(cloud.rgb[i]);
      if (cloud.has_normals()) cloud_.normals.push_back(cloud.normals[i]);
      if (!cloud.curvature.empty()) cloud_.curvature.push_back(cloud.curvature[i]);
    }
    cloud_.width = std::uint32_t(cloud_.size());
  }
  const PointCloud& cloud() const { return cloud_; }

 private:
  double voxel_;
  std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, std::size_t> occupied_;
  PointCloud cloud_;
};

}  // namespace

std::vector<ScanResult> register_to_map(const std::vector<PointCloud>& scans, const std::vector<Eigen::Isometry3d>& odometry,
                                        const RegisterParams& params, PointCloud& map) {
  if (scans.size() != odometry.size()) throw InternalError("register: one odometry pose per scan needed");
  std::vector<ScanResult> results(scans.size());
  VoxelMap voxels(params.map_voxel);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    if (i == 0) {
      results[0].map_from_scan = odometry[0];
      results[0].pair.converged = true;
    } else {
      results[i].pair = planar_icp(voxels.cloud(), scans[i], odometry[i], params.icp);
      results[i].map_from_scan = results[i].pair.target_from_source;
    }
    // A scan that did not converge keeps its estimate but does not grow the map.
    if (results[i].pair.converged) voxels.add(transformed(scans[i], results[i].map_from_scan));
  }
  map = voxels.cloud();
  return results;
}

}  // namespace semap::register_scans
