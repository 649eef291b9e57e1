#pragma once
// Scan-to-map registration of the poses of a dataset (issue 4, first method): each scan is
// aligned, from its odometry guess, to a voxel map of the scans registered before it; the
// first scan anchors the map at its odometry pose. The pose graph over all pairs comes next.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "planar_icp.hpp"
#include "semap/common/pointcloud.hpp"

namespace semap::register_scans {

struct RegisterParams {
  PlanarIcpParams icp;
  double map_voxel = 0.03;  // m: the map keeps one point per voxel (the first to arrive)
  bool local_step = true;   // align the sweeps of each pose to each other first
};

struct LocalResult {
  std::size_t sweeps = 0, aligned = 0;  // sweeps in the scan; how many converged onto the others
  double largest_correction_deg = 0;    // the largest turn correction applied
};

// The paper's local level: the robot turned in place between the sweeps of one pose by
// commanded angles only, so each sweep (flags bits 8-15) is aligned in x, y and yaw to the
// sweeps before it. A cloud without sweep bits, or with one sweep, is returned unchanged.
PointCloud align_sweeps(const PointCloud& scan, const PlanarIcpParams& params, LocalResult& result);

struct ScanResult {
  Eigen::Isometry3d map_from_scan = Eigen::Isometry3d::Identity();
  PairResult pair;  // against the map (the first scan: no pair, converged)
  LocalResult local;
};

// `scans` in the scan frames (normals and curvature expected); `odometry` the map-from-scan
// guesses. Returns one result per scan and fills `map` with the registered, voxelised cloud.
std::vector<ScanResult> register_to_map(const std::vector<PointCloud>& scans, const std::vector<Eigen::Isometry3d>& odometry,
                                        const RegisterParams& params, PointCloud& map);

// Moves a cloud (points, normals) by a rigid transform.
PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& transform);

}  // namespace semap::register_scans
