#pragma once
// Small geometry shared by the interpretation stages: euclidean clusters, planes with an
// in-plane basis, 2D convex hulls and polygon tests. No PCL here (widely included).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace semap {

// Connected components of `members` (indices into `points`) where two points join when they are
// within `tolerance`; components smaller than `min_size` are dropped. Components are ordered by
// their smallest member and members ascend, so the result does not depend on thread count.
std::vector<std::vector<std::uint32_t>> euclidean_clusters(const std::vector<Eigen::Vector3f>& points,
                                                          const std::vector<std::uint32_t>& members, double tolerance,
                                                          std::size_t min_size);

// A plane n.p + d = 0 with unit n and a right-handed in-plane basis (u, v, n): for vertical
// planes v is the world's up direction projected into the plane, so rectangles stand upright.
struct PlaneFrame {
  Eigen::Vector3d normal, u, v;
  double d = 0;
  PlaneFrame() = default;
  PlaneFrame(const Eigen::Vector4d& coefficients, const Eigen::Vector3d& up);
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
  Eigen::Vector2d to_plane(const Eigen::Vector3d& p) const { return {u.dot(p), v.dot(p)}; }
  // The point of the plane with in-plane coordinates `q`.
  Eigen::Vector3d from_plane(const Eigen::Vector2d& q) const { return -d * normal + q.x() * u + q.y() * v; }
};

// Least-squares plane (centroid, smallest principal axis) of the points; the normal keeps the
// sign of `towards`.
Eigen::Vector4d fit_plane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& towards);

// Convex hull (Andrew's monotone chain), counter-clockwise, without collinear points.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points);
double polygon_area(const std::vector<Eigen::Vector2d>& polygon);
// For a counter-clockwise convex polygon: is q inside or on it (within `margin`, m)?
bool inside_convex(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q, double margin = 0.0);

// Median and median absolute deviation (both 0 for no values).
struct RobustStats {
  double median = 0, mad = 0;
};
RobustStats median_and_mad(std::vector<double> values);

}  // namespace semap
