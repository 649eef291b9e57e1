#pragma once
// Blodow et al. IV-B1: registered scans into an OctoMap occupancy octree by ray casting from
// each sweep's sensor origin (voxels occupied, free or unknown), and the fringe: free voxels
// next to unknown space, where the next scan learns most.
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <vector>

namespace semap::octree {

// One sweep in the map frame: its points and the laser's centre they were seen from.
struct SweepRays {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> points;
};

// Inserts one scan pose's sweeps as OctoMap's insertPointCloud does for each (every voxel a
// ray passes is updated free once, every end point's voxel occupied once, occupied winning),
// with the rays cast in parallel (TBB) and each voxel's update made once, in key order. Same
// voxel states as insertPointCloud sweep by sweep; the stage's --threads bound the parallelism.
void insert_scan(octomap::OcTree& tree, const std::vector<SweepRays>& sweeps);
// Every scan pose (in order) into an empty tree: the same updates, applied to a dense log-odds
// grid over the rays' box in parallel (each voxel's sequence of updates is independent), the
// tree built once from the grid at the end. The same log-odds floats as updateNode's, voxel for
// voxel; a box too large for memory (`max_grid_voxels`) or a tree not empty goes the first way.
void insert_scans(octomap::OcTree& tree, const std::vector<std::vector<SweepRays>>& scans, std::size_t max_grid_voxels = std::size_t(1) << 30);
// OctoMap's own insertPointCloud, sweep by sweep (the peer, and the reference for agreement).
void insert_scan_octomap(octomap::OcTree& tree, const std::vector<SweepRays>& sweeps);

struct FringeParams {
  int min_unknown_neighbours = 8;  // of 26: the authors' code took more than 7
  double min_height = 0.0, max_height = 2.2;  // m: the band fringe voxels are kept in (no ceiling)
};

struct VoxelCounts {
  std::size_t occupied = 0, free = 0;  // at the finest resolution
};

// Fringe voxels' centres, sorted by key (deterministic whatever the threads).
std::vector<Eigen::Vector3d> fringe_voxels(const octomap::OcTree& tree, const FringeParams& params);
VoxelCounts count_voxels(const octomap::OcTree& tree);

// Voxels whose state (occupied, free, unknown) differs between two trees of one resolution,
// over the union of their known voxels; and how many voxels that union has.
struct Agreement {
  std::size_t compared = 0, differing = 0;
};
Agreement compare_trees(const octomap::OcTree& a, const octomap::OcTree& b);

}  // namespace semap::octree
