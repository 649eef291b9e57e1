#include "semap/common/geometry.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "semap/common/kdtree.hpp"

namespace semap {

std::vector<std::vector<std::uint32_t>> euclidean_clusters(const std::vector<Eigen::Vector3f>& points,
                                                          const std::vector<std::uint32_t>& members, double tolerance,
                                                          std::size_t min_size) {
  std::vector<Eigen::Vector3f> subset;
  subset.reserve(members.size());
  for (auto m : members) subset.push_back(points[m]);
  std::vector<std::vector<std::uint32_t>> clusters;
  if (subset.empty()) return clusters;
  const KdTree tree(subset);
  // Neighbours in parallel, then a union-find: the components do not depend on the order.
  std::vector<std::vector<std::uint32_t>> later(subset.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, subset.size(), 512), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::pair<std::uint32_t, float>> near;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      tree.radius(subset[i], float(tolerance), near, false);
      for (const auto& [j, d2] : near)
        if (j > i) later[i].push_back(j);
    }
  });
  std::vector<std::uint32_t> parent(subset.size());
  for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto root = [&](std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::uint32_t i = 0; i < later.size(); ++i)
    for (auto j : later[i]) {
      const std::uint32_t a = root(i), b = root(j);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the smallest index is the root
    }
  std::vector<std::int64_t> cluster_of(subset.size(), -1);
  std::vector<std::vector<std::uint32_t>> all;
  for (std::uint32_t i = 0; i < subset.size(); ++i) {  // ascending: clusters ordered by their smallest member
    const std::uint32_t r = root(i);
    if (cluster_of[r] < 0) cluster_of[r] = std::int64_t(all.size()), all.emplace_back();
    all[std::size_t(cluster_of[r])].push_back(i);
  }
  for (auto& c : all) {
    if (c.size() < min_size) continue;
    std::vector<std::uint32_t> cluster;
    cluster.reserve(c.size());
    for (auto i : c) cluster.push_back(members[i]);
    std::sort(cluster.begin(), cluster.end());
    clusters.push_back(std::move(cluster));
  }
  return clusters;
}

PlaneFrame::PlaneFrame(const Eigen::Vector4d& coefficients, const Eigen::Vector3d& up) {
  const double norm = coefficients.head<3>().norm();
  normal = coefficients.head<3>() / norm;
  d = coefficients[3] / norm;
  Eigen::Vector3d up_in_plane = up - up.dot(normal) * normal;
  if (up_in_plane.norm() < 0.3) {  // a horizontal plane: u along the world's x where possible
    Eigen::Vector3d x = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(normal) * normal;
    if (x.norm() < 0.3) x = Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(normal) * normal;
    u = x.normalized();
    v = normal.cross(u);
  } else {
    v = up_in_plane.normalized();
    u = v.cross(normal);
  }
}

Eigen::Vector4d fit_plane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& towards) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= double(std::max<std::size_t>(points.size(), 1));
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) covariance += (p - centroid) * (p - centroid).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Eigen::Vector3d n = solver.eigenvectors().col(0);
  if (n.dot(towards) < 0) n = -n;
  return {n.x(), n.y(), n.z(), -n.dot(centroid)};
}

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (const auto& p : points) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

double polygon_area(const std::vector<Eigen::Vector2d>& polygon) {
  double twice = 0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& a = polygon[i];
    const auto& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return std::abs(twice) / 2;
}

bool inside_convex(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q, double margin) {
  if (polygon.size() < 3) return false;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d edge = polygon[(i + 1) % polygon.size()] - polygon[i];
    const Eigen::Vector2d to_q = q - polygon[i];
    // Signed distance to the edge's line, positive inside (left of a counter-clockwise edge).
    if ((edge.x() * to_q.y() - edge.y() * to_q.x()) / edge.norm() < -margin) return false;
  }
  return true;
}

RobustStats median_and_mad(std::vector<double> values) {
  RobustStats s;
  if (values.empty()) return s;
  auto median_of = [](std::vector<double>& v) {
    const std::size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + mid, v.end());
    const double upper = v[mid];
    if (v.size() % 2) return upper;
    return (upper + *std::max_element(v.begin(), v.begin() + mid)) / 2;
  };
  s.median = median_of(values);
  for (auto& x : values) x = std::abs(x - s.median);
  s.mad = median_of(values);
  return s;
}

}  // namespace semap
