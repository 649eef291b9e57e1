#pragma once
// Blodow et al. IV-B1: registered scans into an OctoMap occupancy octree by ray casting from
// each sweep's sensor origin (voxels occupied, free or unknown), and the fringe: free voxels
// next to unknown space, where the next scan learns most.
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace semap::octree {

// OctoMap's computeRayKeys (Amanatides and Woo's 3D DDA), step for step and in the same
// arithmetic, calling `visit` for each free key instead of filling a KeyRay: the same keys,
// without the copies. False when an end lies outside the tree.
template <class Visit>
bool trace_ray(const octomap::OcTree& tree, const octomap::point3d& origin, const octomap::point3d& end, Visit&& visit) {
  octomap::OcTreeKey key_origin, key_end;
  if (!tree.coordToKeyChecked(origin, key_origin) || !tree.coordToKeyChecked(end, key_end)) return false;
  if (key_origin == key_end) return true;
  visit(key_origin);
  octomap::point3d direction = (end - origin);
  const float length = (float)direction.norm();
  direction /= length;
  int step[3];
  double t_max[3], t_delta[3];
  octomap::OcTreeKey current = key_origin;
  const double resolution = tree.getResolution();
  for (unsigned i = 0; i < 3; ++i) {
    step[i] = direction(i) > 0.0 ? 1 : direction(i) < 0.0 ? -1 : 0;
    if (step[i] != 0) {
      double border = tree.keyToCoord(current[i]);
      border += (float)(step[i] * resolution * 0.5);
      t_max[i] = (border - origin(i)) / direction(i);
      t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  while (true) {
    const unsigned dim = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    current[dim] += step[dim];
    t_max[dim] += t_delta[dim];
    if (current == key_end) return true;
    if (std::min(std::min(t_max[0], t_max[1]), t_max[2]) > length) return true;
    visit(current);
  }
}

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
// What inserting `scans` into an empty tree holds at its peak, in bytes: the dense grid (when
// insert_scans takes it) and the tree's leaves before pruning, one per distinct voxel the rays
// cross (at most the rays' voxel steps, at most the key box). An estimate, to refuse a job that
// cannot fit before OctoMap allocates it voxel by voxel.
std::uint64_t insertion_bytes(const octomap::OcTree& tree, const std::vector<std::vector<SweepRays>>& scans,
                              std::size_t max_grid_voxels = std::size_t(1) << 30);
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

// An OctoMap .ot file as an OcTree; InputError naming the file when it is not one (its header
// is checked first: OctoMap prints its own complaint about a foreign file).
std::unique_ptr<octomap::OcTree> read_octree(const std::filesystem::path& path);

// Voxels whose state (occupied, free, unknown) differs between two trees of one resolution,
// over the union of their known voxels; and how many voxels that union has.
struct Agreement {
  std::size_t compared = 0, differing = 0;
};
Agreement compare_trees(const octomap::OcTree& a, const octomap::OcTree& b);

}  // namespace semap::octree
