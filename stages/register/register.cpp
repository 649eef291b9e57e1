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

PointCloud align_sweeps(const PointCloud& scan, const PlanarIcpParams& params, LocalResult& result) {
  result = LocalResult{};
  if (scan.flags.size() != scan.size()) return scan;
  std::map<std::uint32_t, std::vector<std::size_t>> by_sweep;
  for (std::size_t i = 0; i < scan.size(); ++i) by_sweep[sweep_of(scan.flags[i])].push_back(i);
  result.sweeps = by_sweep.size();
  if (by_sweep.size() < 2) return scan;
  // Turning in place changes the heading only, by a little: yaw alone, from near correspondences.
  PlanarIcpParams local = params;
  local.yaw_only = true;
  local.start_distance = params.overlap_radius;
  PointCloud aligned = scan.subset(by_sweep.begin()->second);
  for (auto it = std::next(by_sweep.begin()); it != by_sweep.end(); ++it) {
    const PointCloud sweep = scan.subset(it->second);
    const PairResult pair = planar_icp(aligned, sweep, Eigen::Isometry3d::Identity(), local);
    const PointCloud placed = pair.converged ? transformed(sweep, pair.target_from_source) : sweep;
    if (pair.converged) {
      ++result.aligned;
      result.largest_correction_deg =
          std::max(result.largest_correction_deg, std::abs(Eigen::AngleAxisd(pair.target_from_source.linear()).angle()) * 180 / M_PI);
    }
    // Appending keeps every attribute aligned with its point (subset() kept them all).
    aligned.points.insert(aligned.points.end(), placed.points.begin(), placed.points.end());
    if (aligned.has_rgb()) aligned.rgb.insert(aligned.rgb.end(), placed.rgb.begin(), placed.rgb.end());
    if (aligned.has_normals()) aligned.normals.insert(aligned.normals.end(), placed.normals.begin(), placed.normals.end());
    if (!aligned.curvature.empty()) aligned.curvature.insert(aligned.curvature.end(), placed.curvature.begin(), placed.curvature.end());
    aligned.flags.insert(aligned.flags.end(), placed.flags.begin(), placed.flags.end());
    if (aligned.has_labels()) aligned.labels.insert(aligned.labels.end(), placed.labels.begin(), placed.labels.end());
  }
  aligned.width = std::uint32_t(aligned.size());
  aligned.sensor_origin = scan.sensor_origin;
  return aligned;
}

std::vector<ScanResult> register_to_map(const std::vector<PointCloud>& scans, const std::vector<Eigen::Isometry3d>& odometry,
                                        const RegisterParams& params, PointCloud& map) {
  if (scans.size() != odometry.size()) throw InternalError("register: one odometry pose per scan needed");
  std::vector<ScanResult> results(scans.size());
  VoxelMap voxels(params.map_voxel);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    // Local level first (the sweeps of one pose), then the pose against the map.
    const PointCloud scan = params.local_step ? align_sweeps(scans[i], params.icp, results[i].local) : scans[i];
    if (i == 0) {
      results[0].map_from_scan = odometry[0];
      results[0].pair.converged = true;
    } else {
      results[i].pair = planar_icp(voxels.cloud(), scan, odometry[i], params.icp);
      results[i].map_from_scan = results[i].pair.target_from_source;
    }
    // A scan that did not converge keeps its estimate but does not grow the map.
    if (results[i].pair.converged) voxels.add(transformed(scan, results[i].map_from_scan));
  }
  map = voxels.cloud();
  return results;
}

}  // namespace semap::register_scans
