#include "temporal_difference.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "preprocess.hpp"
#include "semap/common/geometry.hpp"
#include "semap/common/kdtree.hpp"
#include "semap/common/pointcloud.hpp"

namespace semap::interact {
namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::size_t(q * double(v.size() - 1) + 0.5)];
}

}  // namespace

std::vector<Eigen::Vector3f> unveiled_points(const std::vector<Eigen::Vector3f>& beams, const Eigen::Vector3f& sensor,
                                             double min_angle_deg) {
  std::vector<Eigen::Vector3f> kept;
  if (min_angle_deg <= 0) {
    for (const auto& p : beams)
      if (p.allFinite()) kept.push_back(p);
    return kept;
  }
  PointCloud line;
  line.points = beams;
  line.sensor_origin = sensor;
  for (auto i : preprocess::unveiled_indices(line, min_angle_deg)) kept.push_back(beams[i]);
  return kept;
}

FrontMeasure measure_front(const std::vector<Eigen::Vector3f>& before, const std::vector<Eigen::Vector3f>& after,
                           const Articulation& joint, const std::vector<Eigen::Vector3d>& trajectory,
                           const DiffParams& params, const std::optional<Eigen::Vector3d>& after_sensor,
                           const std::optional<Eigen::Vector3d>& before_sensor,
                           const std::vector<Eigen::Vector3f>* whole_before,
                           const std::vector<Eigen::Vector3f>* whole_after) {
  FrontMeasure out;
  if (joint.type != JointType::Prismatic && joint.type != JointType::Revolute) {
    out.why = "no joint to measure a front of";
    return out;
  }
  if (before.empty() || after.empty()) {
    out.why = "a scan has no points";
    return out;
  }
  // After-only points: no before-point near, or in space the scan before saw through.
  const KdTree before_tree(before);
  const bool by_beams = after_sensor && before_sensor && params.beam_tolerance_deg > 0 && (*after_sensor - *before_sensor).norm() <= 0.01;
  std::vector<Eigen::Vector3f> before_beams;  // unit directions from the sensor before
  std::vector<float> before_ranges;
  if (by_beams) {
    const Eigen::Vector3f origin = before_sensor->cast<float>();
    for (const auto& p : before) {
      const float range = (p - origin).norm();
      before_beams.push_back(range > 0 ? Eigen::Vector3f((p - origin) / range) : Eigen::Vector3f::Zero());
      before_ranges.push_back(range);
    }
  }
  const KdTree beam_tree(before_beams);
  const float beam_chord = float(2 * std::sin(params.beam_tolerance_deg * M_PI / 360));
  std::vector<char> moved(after.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, after.size(), 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::uint32_t> index;
    std::vector<float> d2;
    std::vector<std::pair<std::uint32_t, float>> same_beam;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      moved[i] = before_tree.knn(after[i], 1, index, d2) == 0 || d2[0] > params.diff_radius * params.diff_radius;
      if (moved[i] || !by_beams) continue;
      const Eigen::Vector3f ray = after[i] - after_sensor->cast<float>();
      const float reach = ray.norm();
      if (reach <= 0 || beam_tree.radius(ray / reach, beam_chord, same_beam, false) == 0) continue;
      moved[i] = std::all_of(same_beam.begin(), same_beam.end(),
                             [&](const auto& b) { return before_ranges[b.first] > reach + float(params.diff_radius); });
    }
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
  if (whole_before && whole_after) {
    // One step out, not grown: grazing noise beside the front does not chain on.
    std::vector<Eigen::Vector3f> cluster;
    for (auto i : out.front) cluster.push_back(out.difference[i]);
    const KdTree cluster_tree(cluster), whole_before_tree(*whole_before), unveiled_after_tree(after);
    std::vector<std::uint32_t> index;
    std::vector<float> d2;
    const float reach = float(params.outlier_radius), radius2 = float(params.diff_radius * params.diff_radius);
    for (const auto& p : *whole_after) {
      if (cluster_tree.knn(p, 1, index, d2) == 0 || d2[0] > reach * reach) continue;
      if (unveiled_after_tree.knn(p, 1, index, d2) == 1 && d2[0] == 0) continue;  // in the cluster's scan already
      if (whole_before_tree.knn(p, 1, index, d2) == 1 && d2[0] <= radius2) continue;
      out.front.push_back(std::uint32_t(out.difference.size()));
      out.difference.push_back(p);
    }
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
    // The handle stands off the leaf, so the leaf's own direction comes from its points: their
    // principal direction across the hinge axis.
    const Eigen::Vector3d axis = joint.revolute.axis.normalized();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> flat;
    for (auto i : out.front) {
      const Eigen::Vector3d d = out.difference[i].cast<double>() - joint.revolute.origin;
      flat.push_back(d - d.dot(axis) * axis);
      mean += flat.back();
    }
    mean /= double(flat.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const auto& f : flat) covariance += (f - mean) * (f - mean).transpose();
    Eigen::Vector3d leaf = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvectors().col(2);
    if (leaf.dot(radial) < 0) leaf = -leaf;
    view = axis.cross(leaf).normalized();
  }
  v = up - up.dot(view) * view;
  if (v.norm() < 0.3) v = joint.type == JointType::Revolute ? (grasp_end - joint.revolute.origin).normalized() : Eigen::Vector3d::UnitX();
  v = (v - v.dot(view) * view).normalized();
  const Eigen::Vector3d u = v.cross(view);
  // The face: the densest layer across the view within 10 cm of the front's outermost points (a
  // drawer's box lies behind its panel, a handle stands out of it; an opened door is all face);
  // its plane's offset along the view is the median of that layer.
  std::vector<double> along;
  for (auto i : out.front) along.push_back(view.dot(out.difference[i].cast<double>()));
  const double outermost = percentile(along, 0.98);
  std::vector<int> layer(10, 0);
  for (double a : along)
    if (a > outermost - 0.1 && a <= outermost) ++layer[std::min(9, int((outermost - a) / 0.01))];
  double face_offset = outermost - 0.01 * (double(std::max_element(layer.begin(), layer.end()) - layer.begin()) + 0.5);
  for (int round = 0; round < 2; ++round) {
    std::vector<double> near;
    for (double a : along)
      if (std::abs(a - face_offset) <= 0.5 * params.door_thickness) near.push_back(a);
    face_offset = percentile(near, 0.5);
  }
  out.face.clear();
  out.face_index.clear();
  // With the sensor known, the face's points on its side of the plane only: the strip of the
  // front's edge lies behind the face, and moved along its beams onto the face's plane it would
  // widen the outline by the front's thickness.
  const double towards_sensor = after_sensor ? (view.dot(*after_sensor) >= face_offset ? 1.0 : -1.0) : 0.0;
  for (std::size_t k = 0; k < out.front.size(); ++k) {
    if (std::abs(along[k] - face_offset) > params.door_thickness) continue;
    if (after_sensor && towards_sensor * (along[k] - face_offset) < -0.003) continue;
    Eigen::Vector3d p = out.difference[out.front[k]].cast<double>();
    if (after_sensor) {
      // Along the beam onto the plane; beams more than 60 degrees off the plane's normal stay where
      // they were measured: the plane's own error would move them more than their noise.
      const Eigen::Vector3d beam = p - *after_sensor;
      const double reach = view.dot(beam);
      if (std::abs(reach) > 0.5 * beam.norm()) {
        const double t = (face_offset - view.dot(*after_sensor)) / reach;
        if (t > 0.8 && t < 1.25) p = *after_sensor + t * beam;
      }
    }
    out.face.push_back(p.cast<float>());
    out.face_index.push_back(out.front[k]);
  }
  if (out.face.size() < params.min_cluster) {
    out.why = "too few new points on the front's face";
    return out;
  }
  // The outline from trimmed extents: the outermost share of the points on each side is dropped
  // and the length it covered added back at the density next to that side (a tall door's
  // bottom, far and steep below the laser, holds a sixth of its middle's points per cm). A few
  // points of the front's edge strip or of a handle's end survive any cut; the hull would
  // follow them.
  std::vector<double> across_face, up_face;
  for (const auto& f : out.face) across_face.push_back(u.dot(f.cast<double>())), up_face.push_back(v.dot(f.cast<double>()));
  constexpr double kTrim = 0.005, kEdgeWindow = 0.05;  // m: the density next to a side, over this much of the face
  auto trimmed = [&](std::vector<double> values, double& lo, double& hi) {
    std::sort(values.begin(), values.end());
    const double a = percentile(values, kTrim), b = percentile(values, 1 - kTrim), dropped = kTrim * double(values.size());
    const double window = std::min(kEdgeWindow, (b - a) / 4);
    auto pad = [&](double from, double to) {
      const auto inside = std::upper_bound(values.begin(), values.end(), to) - std::lower_bound(values.begin(), values.end(), from);
      return inside > 0 ? dropped * window / double(inside) : kTrim * (b - a) / (1 - 2 * kTrim);
    };
    lo = a - pad(a, a + window), hi = b + pad(b - window, b);
  };
  double ulo, uhi, vlo, vhi;
  trimmed(across_face, ulo, uhi);
  trimmed(up_face, vlo, vhi);
  if (joint.type == JointType::Revolute) {
    // A door reaches from its hinge to its free edge; near the hinge the opened leaf stays within
    // the difference radius of where it was closed, so it is measured from the fitted hinge line.
    const Eigen::Vector3d axis = joint.revolute.axis.normalized(), radial = (grasp_end - joint.revolute.origin).normalized();
    // Untrimmed: seen edge-on from where the robot stood, the free edge has few points.
    double reach = 0;
    for (const auto& f : out.face) {
      const Eigen::Vector3d d = f.cast<double>() - joint.revolute.origin;
      reach = std::max(reach, (d - d.dot(axis) * axis).norm());
    }
    const bool radial_across = std::abs(u.dot(radial)) > std::abs(v.dot(radial));
    const Eigen::Vector3d& direction = radial_across ? u : v;
    const double hinge = direction.dot(joint.revolute.origin);
    double& lo = radial_across ? ulo : vlo;
    double& hi = radial_across ? uhi : vhi;
    if (direction.dot(radial) > 0)
      lo = hinge, hi = hinge + reach;
    else
      lo = hinge - reach, hi = hinge;
  }
  out.width = uhi - ulo;
  out.height = vhi - vlo;
  for (const auto& [a, b] : {std::pair{ulo, vlo}, std::pair{uhi, vlo}, std::pair{uhi, vhi}, std::pair{ulo, vhi}})
    out.outline.push_back(a * u + b * v + face_offset * view);
  out.view = view;
  out.across = u;
  out.upright = v;
  if (joint.type == JointType::Prismatic) {
    // As the paper: the distance between the front planes before and after (after: the face's). Before: the points
    // the scan after no longer has, within the front's outline seen along the axis.
    const KdTree after_tree(after);
    std::vector<double> old_front;
    std::vector<std::uint32_t> index;
    std::vector<float> d2;
    for (const auto& p : before) {
      const Eigen::Vector3d q = p.cast<double>();
      const double pu = u.dot(q), pv = v.dot(q);
      if (pu < ulo || pu > uhi || pv < vlo || pv > vhi) continue;
      if (after_tree.knn(p, 1, index, d2) == 1 && d2[0] <= params.diff_radius * params.diff_radius) continue;
      old_front.push_back(view.dot(q));
    }
    if (old_front.size() < params.outlier_neighbours + 1) {
      out.why = "the front's place before opening is not in the scan before";
      return out;
    }
    out.depth = std::abs(face_offset - percentile(old_front, 0.5));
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
