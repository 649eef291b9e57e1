#include "temporal_difference.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "semap/common/geometry.hpp"
#include "semap/common/kdtree.hpp"

namespace semap::interact {
namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::size_t(q * double(v.size() - 1) + 0.5)];
}

}  // namespace

FrontMeasure measure_front(const std::vector<Eigen::Vector3f>& before, const std::vector<Eigen::Vector3f>& after, const Articulation& joint,
                           const std::vector<Eigen::Vector3d>& trajectory, const DiffParams& params) {
  FrontMeasure out;
  if (joint.type != JointType::Prismatic && joint.type != JointType::Revolute) {
    out.why = "no joint to measure a front of";
    return out;
  }
  if (before.empty() || after.empty()) {
    out.why = "a scan has no points";
    return out;
  }
  // After-only points.
  const KdTree before_tree(before);
  std::vector<char> moved(after.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, after.size(), 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::uint32_t> index;
    std::vector<float> d2;
    for (std::size_t i = range.begin(); i != range.end(); ++i)
      moved[i] = before_tree.knn(after[i], 1, index, d2) == 0 || d2[0] > params.diff_radius * params.diff_radius;
  });
  std::vector<Eigen::Vector3f> candidates;
  for (std::size_t i = 0; i < after.size(); ++i)
    if (moved[i]) candidates.push_back(after[i]);
  // Scans from one standpoint share nearly everything but the front; scans that do not are not
  // before and after of one opening.
  const double common = 1.0 - double(candidates.size()) / double(after.size());
  if (common < params.min_common) {
    out.why = "the scans before and after do not overlap (" + std::to_string(int(common * 100)) + " % of the points in common)";
    return out;
  }
  if (candidates.empty()) {
    out.why = "the scans before and after do not differ: nothing opened in view";
    return out;
  }
  // Radius outlier removal.
  const KdTree candidate_tree(candidates);
  std::vector<std::pair<std::uint32_t, float>> near;
  for (const auto& p : candidates)
    if (candidate_tree.radius(p, float(params.outlier_radius), near, false) > params.outlier_neighbours) out.difference.push_back(p);
  std::vector<std::uint32_t> all(out.difference.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  const Eigen::Vector3d grasp_end = trajectory.back();
  double best = 1e9;
  for (auto& cluster : euclidean_clusters(out.difference, all, params.cluster_tolerance, params.min_cluster)) {
    double nearest = 1e9;
    for (auto i : cluster) nearest = std::min(nearest, (out.difference[i].cast<double>() - grasp_end).norm());
    if (nearest <= params.front_reach && nearest < best) best = nearest, out.front = std::move(cluster);
  }
  if (out.front.empty()) {
    out.why = "no cluster of the difference at the gripper's final position (the front is out of view or the scans do not overlap)";
    return out;
  }
  // The direction the front is seen along, and upright axes across it.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d view, v;
  if (joint.type == JointType::Prismatic) {
    view = joint.prismatic.axis;
  } else {
    const Eigen::Vector3d radial = (grasp_end - joint.revolute.origin).normalized();
    view = joint.revolute.axis.cross(radial).normalized();  // the opened door's normal
  }
  if (joint.type == JointType::Revolute) {
    // The door itself: the front's points on its opened plane (through the hinge), not the
    // cupboard it uncovered.
    // on the hinge's side towards the handle (the plane goes on through the cupboard's side).
    const Eigen::Vector3d radial = (grasp_end - joint.revolute.origin).normalized();
    std::vector<std::uint32_t> on_door;
    for (auto i : out.front) {
      const Eigen::Vector3d d = out.difference[i].cast<double>() - joint.revolute.origin;
      if (std::abs(view.dot(d)) <= params.door_thickness && radial.dot(d) >= 0) on_door.push_back(i);
    }
    if (on_door.size() < params.min_cluster) {
      out.why = "too few new points on the opened door's plane";
      return out;
    }
    out.front.swap(on_door);
  }
  v = up - up.dot(view) * view;
  if (v.norm() < 0.3) v = joint.type == JointType::Revolute ? (grasp_end - joint.revolute.origin).normalized() : Eigen::Vector3d::UnitX();
  v = (v - v.dot(view) * view).normalized();
  const Eigen::Vector3d u = v.cross(view);
  double ulo = 1e9, uhi = -1e9, vlo = 1e9, vhi = -1e9;
  std::vector<Eigen::Vector2d> projected;
  for (auto i : out.front) {
    const Eigen::Vector3d p = out.difference[i].cast<double>();
    projected.emplace_back(u.dot(p), v.dot(p));
  }
  for (const auto& q : convex_hull(projected)) ulo = std::min(ulo, q.x()), uhi = std::max(uhi, q.x()), vlo = std::min(vlo, q.y()), vhi = std::max(vhi, q.y());
  out.width = uhi - ulo;
  out.height = vhi - vlo;
  out.view = view;
  out.across = u;
  out.upright = v;
  if (joint.type == JointType::Prismatic) {
    // As the paper: the distance between the front planes before and after. Before: the points
    // the scan after no longer has, within the front's outline seen along the axis.
    const KdTree after_tree(after);
    std::vector<double> old_front, new_front;
    std::vector<std::uint32_t> index;
    std::vector<float> d2;
    for (const auto& p : before) {
      const Eigen::Vector3d q = p.cast<double>();
      const double pu = u.dot(q), pv = v.dot(q);
      if (pu < ulo || pu > uhi || pv < vlo || pv > vhi) continue;
      if (after_tree.knn(p, 1, index, d2) == 1 && d2[0] <= params.diff_radius * params.diff_radius) continue;
      old_front.push_back(view.dot(q));
    }
    for (auto i : out.front) new_front.push_back(view.dot(out.difference[i].cast<double>()));
    if (old_front.size() < params.outlier_neighbours + 1) {
      out.why = "the front's place before opening is not in the scan before";
      return out;
    }
    out.depth = std::abs(percentile(new_front, 0.5) - percentile(old_front, 0.5));
  } else {
    // The cupboard behind the closed door: new points behind the door's closed plane, within
    // its footprint (seen from the front before opening).
    const Eigen::Vector3d closed_normal = joint.revolute.axis.cross((trajectory.front() - joint.revolute.origin).normalized()).normalized();
    const double plane = closed_normal.dot(trajectory.front());
    std::vector<double> behind;
    for (const auto& p : out.difference) {
      const double d = plane - closed_normal.dot(p.cast<double>());
      if (d > 0.02) behind.push_back(d);
    }
    out.depth = percentile(behind, 0.95);
  }
  out.valid = true;
  return out;
}

}  // namespace semap::interact
