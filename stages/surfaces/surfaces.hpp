#pragma once
// Trevor, Rogers, Christensen, "Tables, Counters, and Shelves" IV: horizontal surfaces per 3D
// scan by iterative RANSAC (take the largest plane; not horizontal: remove its inliers and go
// on; horizontal: euclidean-cluster its inliers, keep clusters of min_points, remove, go on;
// until no plane has min_points), surfaces outside the reachable height band skipped; then
// every scan's surfaces in the map frame, merged where their points come within
// merge_distance.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "semap/common/pointcloud.hpp"

namespace semap::surfaces {

struct Params {
  double distance = 0.02;          // m: RANSAC inlier distance
  bool noise_band = true;          // the final inliers within five robust sigmas of the plane's own noise (at most distance)
  int iterations = 1000;           // RANSAC iterations at most (fewer once 99.9 % sure of the largest plane)
  double sample_radius = 0.15;     // m: a hypothesis's 2nd and 3rd points within this of its 1st (0: anywhere)
  double horizontal_deg = 10;      // a plane this close to level is a surface
  double normal_deg = 30;          // with normals: an inlier's normal within this of the plane's
  double grazing_deg = 5;          // points the sensor saw this close to the plane's own direction are judged by distance alone
  double cluster_tolerance = 0.10;  // m: Trevor et al.'s euclidean clustering
  std::size_t min_points = 500;    // a plane, and a surface cluster, needs this many points
  bool height_band = true;         // false when the up direction is estimated (no floor to measure from)
  double min_height = 0.3, max_height = 2.2;  // m above the floor: what the robot can reach
  double min_fill = 0.25;          // share of its hull a surface covers with cluster_tolerance cells: a scan line
                                   // along a wall (its normals ill-defined, so level-looking) only outlines one
  double min_width = 0.10;         // m: a surface is this wide across (5th to 95th percentile); a band of points
                                   // along a wall, its normals ill-defined by the scan lines, is not
  bool drop_wall_points = true;    // a plane's points with the cloud going on straight above and below them (4 to
                                   // 14 cm, in their 2 cm column) are a wall's band, not a surface's
  double min_elevation_deg = 3;    // a surface is seen from above, the sensor at least this far over it: level
                                   // bands at the laser's own height (where every tilted line meets the side
                                   // walls, normals ill-defined) and undersides are not surfaces
  double shadow_gap = 0.5;         // m: a camera cloud's pieces of one plane this close whose gap is shadow or
                                   // what stands in front of the plane are one (0: off)
  double merge_distance = 0.05;    // m: surfaces with points this close (and heights this close) are one
  bool join_fragments = true;      // clusters below min_points join a surface they touch (never stand alone)
  std::size_t fragment_min_points = 50;  // a fragment has this many points at least
  double fragment_height = 0.02;   // m: and lies this close to the surface's height
  double thin_voxel = 0.01;        // m: a merged surface keeps one point per voxel
};

struct Surface {
  double height = 0;                        // along up
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector3f> points;      // map frame
  std::vector<std::uint32_t> indices;       // into the scan's cloud (one-scan runs)
  std::vector<int> scans;                   // the scans it was seen in, ascending
  bool fragment = false;                    // below min_points: only joins a surface, never one alone
  std::vector<Eigen::Vector2d> hull;        // convex hull in (e0, e1), counter-clockwise
  double hull_area = 0;                     // m2
  double area = 0;                          // m2 covered (2 cm cells with points)
};

struct ScanReport {
  std::size_t planes = 0, horizontal = 0, small_clusters = 0, out_of_band = 0, sparse = 0, not_from_above = 0;
  std::size_t fragments = 0;  // small clusters kept to join a surface
  std::vector<std::size_t> lost_cluster_sizes;  // clusters of horizontal planes below min_points (what the rule loses)
};

// The horizontal frame: e0, e1 span the level plane, up completes it.
struct Frame {
  Eigen::Vector3d e0 = Eigen::Vector3d::UnitX(), e1 = Eigen::Vector3d::UnitY(), up = Eigen::Vector3d::UnitZ();
  explicit Frame(const Eigen::Vector3d& up_direction = Eigen::Vector3d::UnitZ());
  Eigen::Vector2d level(const Eigen::Vector3f& p) const { return {e0.dot(p.cast<double>()), e1.dot(p.cast<double>())}; }
};

// Surfaces of one cloud (already in the map frame) seen from scan `scan`.
std::vector<Surface> scan_surfaces(const PointCloud& cloud, const Frame& frame, const Params& params, std::uint64_t seed, int scan,
                                   ScanReport& report);

// The up direction of a cloud in a camera frame: the normal of its largest plane, turned
// towards the sensor (a table or floor seen from above).
Eigen::Vector3d estimate_up(const PointCloud& cloud, const Params& params, std::uint64_t seed);

// Normals of an organized cloud (a camera's) from its pixel neighbours `pixels` either way (a
// Kinect's depth noise needs a centimetre or so of baseline); NaN where a neighbour is missing
// or lies beyond a depth step of `step` m.
std::vector<Eigen::Vector3f> organized_normals(const PointCloud& cloud, int pixels = 6, double step = 0.03);

// Every scan's surfaces merged: connected where heights and points come within merge_distance
// (fragments, and two surfaces of one scan: within fragment_height); groups of fragments alone are
// dropped.
std::vector<Surface> merge_surfaces(std::vector<Surface> all, const Frame& frame, const Params& params);

// Hull and areas of a surface from its points.
void outline(Surface& surface, const Frame& frame);

}  // namespace semap::surfaces
