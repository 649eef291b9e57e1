#pragma once
// Blodow et al. IV-B2,3: the next best view. A visibility kernel K(phi, d_min, d_max) per
// heading bin, summed as a stencil over the fringe voxels (C_F) and the occupied voxels (C_O);
// C = min(C_F, C_O) rewards views that see new space and enough known surface to register
// against. C is zero where the robot cannot stand (the dilated navigation map) or no floor was
// seen. Views are sampled with probability proportional to C, the laser model is cast from each
// in the octree, and views are ranked by reward times the entropy of what they would see.
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <string>
#include <unordered_set>
#include <vector>

#include "semap/common/image.hpp"

namespace semap::nbv {

struct Params {
  int orientations = 8;        // heading bins (paper: 8)
  double cell = 0.10;          // m: costmap cells (paper: 10 cm)
  double min_distance = 1.0;   // m: d_min
  double max_distance = 4.0;   // m: d_max
  double inner_min = 1.0, inner_max = 3.0;  // m: the authors' code weighted 2 inside this band ...
  double inner_angle_deg = 60;              // ... and within +-60 degrees, 1 elsewhere
  double fov_deg = 270;        // the laser's horizontal field of view
  int sweeps = 1;              // fans per view, turning in place by 360 / sweeps degrees (the paper: one tilting sweep)
  double robot_radius = 0.35;  // m: the navigation map's dilation
  double robot_height = 1.6;   // m: occupied voxels from 0.1 m up to this block the base
  double laser_height = 1.2;   // m: where the view's laser sits
  double tilt_min_deg = -45, tilt_max_deg = 45;
  int beams = 68, lines = 16;  // the laser model cast from each view
  double max_range = 8.0;      // m
  int samples = 100;           // views sampled
  // "entropy": the paper's reward C x H; "fringe": a baseline that samples by C_F alone and
  // ranks by the fringe voxels seen (no overlap term: views need not see known surface);
  // "visible": the paper's terms from what the laser model actually sees, min(n_f, n_o) x H (the
  // kernel's C counts fringe behind furniture too); "unknown": the unknown voxels (0 to
  // unknown_max_height) the laser model's rays cross before they hit a surface, x the entropy
  // of unknown and occupied seen (volumetric information gain, with the paper's overlap term);
  // "surface": the same counting only where a seen surface may go on unseen (unseen_surface).
  std::string score = "entropy";
  double unknown_max_height = 2.2;  // m: unknown space above this (the ceiling's) is not counted
};

struct Costmaps {
  int nx = 0, ny = 0, orientations = 0;
  double cell = 0, origin_x = 0, origin_y = 0;  // the lower corner of cell (0, 0)
  std::vector<float> fringe, occupied, cost;   // [orientation][y][x]
  std::vector<std::uint8_t> navigable;         // [y][x]: floor seen and not within the robot's radius of an obstacle
  std::vector<std::uint8_t> floor_seen;        // [y][x]: an occupied voxel at floor height (known ground, free or not)
  std::size_t at(int k, int y, int x) const { return (std::size_t(k) * std::size_t(ny) + std::size_t(y)) * std::size_t(nx) + std::size_t(x); }
};

// The kernel's weight for a robot at offset (dx, dy) from a target, facing `heading` (rad).
double kernel(double dx, double dy, double heading, const Params& params);

Costmaps costmaps(const octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& fringe, const Params& params);

using VoxelKeys = std::unordered_set<octomap::OcTreeKey, octomap::OcTreeKey::KeyHash>;

// Where a seen surface may go on unseen: the unknown voxels (0 to max_height) face-adjacent to
// an occupied one, and the floor columns with no occupied voxel (the laser's blind disc under
// every pose, the gaps between its lines farther off), each at its upper floor layer.
VoxelKeys unseen_surface(const octomap::OcTree& tree, double max_height);

struct View {
  double x = 0, y = 0, yaw = 0;
  double reward = 0, entropy = 0, score = 0;
  int fringe_seen = 0, occupied_seen = 0, unknown_seen = 0;
};

// Sampled views (deterministic for a seed), ranked by score, best first.
std::vector<View> rank_views(const octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& fringe, const Costmaps& maps, const Params& params,
                             std::uint64_t seed);

// The costmap stack, one panel per heading; and the views over a top-down map of the octree.
Image costmap_picture(const Costmaps& maps);
Image views_picture(const octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& fringe, const Costmaps& maps, const std::vector<View>& views);

}  // namespace semap::nbv
