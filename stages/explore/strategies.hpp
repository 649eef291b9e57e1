#pragma once
// Where to scan next, by strategy, from what the robot knows (its octree's navigation map,
// fringe voxels and ranked views, all in the map frame):
//   nbv               the paper's next best view: semap-nbv's views, best first
//   nbv_visible       the same ranked by min(fringe, occupied voxels the laser model sees) x entropy
//   nbv_unknown       the same ranked by the unknown space the laser model's rays cross x entropy
//   nbv_surface       the same counting only unknown voxels beside occupied ones (surfaces going on)
//   most_fringe       semap-nbv ranking by fringe voxels seen (C = C_F, no overlap term)
//   nearest_frontier  Yamauchi 1997: the closest place (by path) beside free-unknown boundary
//   random            a random navigable place
// Each gives candidates in its order of preference; the driver takes the first the robot can
// drive to. Reachable means a path over the navigation map's cells from where the robot is.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "semap/common/random.hpp"

namespace semap::explore {

enum class Strategy { NextBestView, VisibleNextBestView, UnknownNextBestView, SurfaceNextBestView, MostFringe, NearestFrontier, Random };
Strategy parse_strategy(const std::string& name);  // InputError naming "explore.strategies"
std::string to_string(Strategy strategy);

struct Pose {
  double x = 0, y = 0, yaw = 0;  // m, m, rad
};

// semap-nbv's costmaps file: the navigation grid (map frame).
struct Navigation {
  int nx = 0, ny = 0;
  double cell = 0, origin_x = 0, origin_y = 0;
  std::vector<std::uint8_t> navigable, floor_seen;
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < nx && y < ny; }
  std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(nx) + std::size_t(x); }
  Eigen::Vector2d centre(int x, int y) const { return {origin_x + (x + 0.5) * cell, origin_y + (y + 0.5) * cell}; }
};
Navigation read_navigation(const std::filesystem::path& costmaps);

// Path lengths (m) over navigable cells from the navigable cell nearest `from`, within
// `snap`: a laser 1.2 m up tilting down to 45 degrees sees the floor from 1.2 m out, so the
// disc the robot stands on is unseen (not navigable) until another scan looks at it. Infinite
// where no path goes.
std::vector<double> path_distances(const Navigation& nav, const Eigen::Vector2d& from, double snap = 2.0);

struct Candidate {
  Pose pose;           // map frame
  double path = 0;     // m over the navigation map
  std::string why;
};

struct StrategyParams {
  double frontier_reach = 0.5;  // m: a frontier goal lies this close (sideways) to a fringe voxel
  double min_move = 0.5;        // m: views and goals this close to an earlier scan pose see nothing new (all but random)
  // 1/m: the next-best-view strategies rank views by score x exp(-path_decay x path): a long
  // drive costs time and brings odometry error the next registration has to undo. 0: score alone.
  double path_decay = 0.0;
};

std::vector<Candidate> candidates(Strategy strategy, const Navigation& nav, const std::vector<double>& distances,
                                  const std::filesystem::path& views, const std::vector<Eigen::Vector3d>& fringe,
                                  const std::vector<Pose>& earlier, const StrategyParams& params, Rng& rng);

std::vector<Eigen::Vector3d> read_fringe(const std::filesystem::path& labels);

}  // namespace semap::explore
