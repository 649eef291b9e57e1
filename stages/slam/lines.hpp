#pragma once
// Wall lines of one 2D laser scan (Trevor, Rogers, Christensen III): RANSAC on pairs of points,
// the line's collinear inliers split where they break into runs, each long and dense run a
// line; its points removed and again, until no line has enough support.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace semap::slam {

struct LineParams {
  double distance = 0.03;     // m: a point this close to the line is an inlier
  int iterations = 150;       // RANSAC pairs per line at most (fewer once 99 % sure)
  int pair_window = 40;       // the pair's second point lies this many beams from the first at most
  int min_points = 25;        // a line needs this many points in one run
  double min_length = 0.4;    // m, and this long
  double max_gap = 0.15;      // m: a run breaks where consecutive inliers along the line are this far apart
  int max_lines = 12;         // per scan
};

// A line in normal form, n(angle) . p = distance with distance >= 0, and the segment of it
// that was seen.
struct LineFeature {
  double angle = 0, distance = 0;  // rad, m
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d::Zero();
  int points = 0;
  double rms = 0;  // m, the points' distances to the line
  Eigen::Vector2d normal() const;
  double length() const { return (end - start).norm(); }
};

// The points of one scan in the base frame, beam order kept: NaN ranges and ranges at or beyond
// range_max are no returns.
std::vector<Eigen::Vector2d> scan_points(const float* ranges, std::size_t beams, double angle_min, double angle_increment,
                                         double range_max, const Eigen::Vector2d& laser_in_base);

std::vector<LineFeature> extract_lines(const std::vector<Eigen::Vector2d>& points, const LineParams& params, std::uint64_t seed);

// The line through `points` by least squares (centroid, principal axis), its segment the
// extreme projections; `points` needs two or more.
LineFeature fit_line(const std::vector<Eigen::Vector2d>& points);

}  // namespace semap::slam
