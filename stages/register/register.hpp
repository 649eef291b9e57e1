#pragma once
// Registration of all scans of a dataset into one map frame, in the paper's two levels:
//   local   the sweeps of one pose (the robot turned in place between them) aligned to each other;
//   global  each scan aligned, from its odometry guess, to a voxel map of the scans before it
//           (those that fail, once more against the map of all the others); then every pair
//           of registered scans that overlap aligned directly, and a pose graph over odometry,
//           consecutive and loop edges solved with Ceres (pose_graph.hpp).
// The first scan anchors the map at its odometry pose. Registration runs on the scans sampled
// to one point per `registration_voxel`; the map is built from the full scans.
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "pairwise.hpp"
#include "pose_graph.hpp"
#include "semap/common/pointcloud.hpp"

namespace semap::register_scans {

struct RegisterParams {
  PairwiseParams pairwise;
  double registration_voxel = 0.07;  // m; 0 registers the full scans
  double map_voxel = 0.03;           // m: the output map keeps one point per voxel
  bool map_point_mean = false;       // the voxel's point: the mean of its points, else the first scan's
  bool local_step = true;            // align the sweeps of each pose to each other first
  bool pose_graph = true;            // the global step after scan-to-map
  double min_overlap = 0.3;          // share of 25 cm cells two scans share to be aligned as a pair
  int max_pairs_per_scan = 4;        // the best-overlapping earlier scans each scan is paired with
  double odometry_sigma_xy = 0.05;   // m, per axis, of each odometry pose
  double odometry_sigma_yaw_deg = 2.0;
  // A scan-to-map result that moves the scan further from its guess than this many stated
  // odometry errors (relative to the first scan's) is a wrong convergence: rejected. 0: no check.
  double max_correction_sigmas = 4.0;
  double pair_sigma_xy = 0.01;       // m, of a converged pairwise result
  double pair_sigma_yaw_deg = 0.2;
};

struct LocalResult {
  std::size_t sweeps = 0, aligned = 0;  // sweeps in the scan; how many converged onto the others
  double largest_correction_deg = 0;    // the largest turn correction applied
  std::map<std::uint32_t, Eigen::Isometry3d> scan_from_sweep;  // the correction of each aligned sweep
};

// The paper's local level: the robot turned in place between the sweeps of one pose by
// commanded angles only, so each sweep (flags bits 8-15) is aligned to the sweeps before it,
// in yaw alone for the planar methods. A cloud without sweep bits, or with one sweep, gives
// no corrections.
LocalResult align_sweeps(const PointCloud& scan, const PairwiseParams& params);
// Moves each sweep of `scan` by its correction; a sweep that did not align is left out (its
// turn unchecked). Unchanged without corrections (no sweep bits, one sweep).
PointCloud apply_sweep_corrections(const PointCloud& scan, const LocalResult& local);

struct ScanResult {
  Eigen::Isometry3d map_from_scan = Eigen::Isometry3d::Identity();
  PairResult to_map;   // scan against the map of the scans before it (the first: none, converged)
  int to_map_order = -1;  // its place in the scan-to-map order, best seen first (0: the first scan); -1: none
  LocalResult local;
  bool registered = false;  // to_map converged (in the first pass or the second); only these build the map
};

struct PairEdge {
  std::size_t target = 0, source = 0;  // scan indices, target < source
  double overlap = 0;                  // share of cells in common before the pair was aligned
  bool loop = false;                   // not consecutive scans: a loop closure
  PairResult result;                   // source in the target's frame
};

struct Registration {
  std::vector<ScanResult> scans;
  std::vector<PairEdge> pairs;
  PoseGraphReport graph;
  PointCloud map;
  // Wall seconds of the steps: local, to_map, pairs+graph, map.
  std::vector<std::pair<std::string, double>> seconds;  // the registered scans in the map frame, one point per map voxel
};

// `scans` in their scan frames (normals and curvature expected); `odometry` the map-from-scan
// guesses, one per scan.
Registration register_poses(const std::vector<PointCloud>& scans, const std::vector<Eigen::Isometry3d>& odometry,
                            const RegisterParams& params);

// Moves a cloud (points, normals, sensor origin) by a rigid transform.
PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& transform);

// Share of the coarse cells occupied by the smaller of two clouds (already in one frame) that
// the other occupies too.
double cell_overlap(const std::vector<std::uint64_t>& sorted_cells_a, const std::vector<std::uint64_t>& sorted_cells_b);
std::vector<std::uint64_t> occupied_cells(const PointCloud& cloud, const Eigen::Isometry3d& pose, double cell);

}  // namespace semap::register_scans
