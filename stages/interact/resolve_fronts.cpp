#include "resolve_fronts.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "pairwise.hpp"
#include "preprocess.hpp"
#include "semap/common/kdtree.hpp"

namespace semap::interact {
namespace {

// The front's measured outline as it was before opening: the joint's motion undone.
std::vector<Eigen::Vector3d> closed_outline(const Opening& o) {
  std::vector<Eigen::Vector3d> out;
  Eigen::Isometry3d undo = Eigen::Isometry3d::Identity();
  if (o.joint.type == JointType::Prismatic) {
    undo = Eigen::Translation3d(-o.joint.prismatic.range * o.joint.prismatic.axis);
  } else {
    undo = Eigen::Translation3d(o.joint.revolute.origin) * Eigen::AngleAxisd(-o.joint.revolute.range, o.joint.revolute.axis) *
           Eigen::Translation3d(-o.joint.revolute.origin);
  }
  for (const auto& corner : o.front.outline) out.push_back(undo * corner);
  return out;
}

// The front plane (not horizontal) the closed outline lies on: its centre within 3 cm of the
// plane, every corner within 5 cm; the nearest such plane, or -1.
int front_plane_of(const planes::PlaneSet& planes, const std::vector<Eigen::Vector3d>& outline, const Eigen::Isometry3d& map_from_stand) {
  if (outline.empty()) return -1;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> corners;
  for (const auto& p : outline) corners.push_back(map_from_stand * p), centre += corners.back();
  centre /= double(corners.size());
  int best = -1;
  double nearest = 0.03;
  for (std::size_t k = 0; k < planes.planes.size(); ++k) {
    const auto& plane = planes.planes[k];
    if (plane.horizontal() || plane.label == planes::Label::Wall) continue;
    auto distance = [&](const Eigen::Vector3d& p) { return std::abs(plane.coefficients.head<3>().dot(p) + plane.coefficients.w()); };
    if (distance(centre) >= nearest) continue;
    if (std::all_of(corners.begin(), corners.end(), [&](const Eigen::Vector3d& p) { return distance(p) < 0.05; }))
      nearest = distance(centre), best = int(k);
  }
  return best;
}

}  // namespace

std::vector<fronts::Hypothesis> resolve_fronts(const PointCloud& map, const planes::PlaneSet& planes, const fixtures::FixtureSet& fixtures,
                                               const std::vector<fronts::Hypothesis>& hypotheses, const std::vector<Opening>& openings,
                                               ResolveReport& report) {
  std::vector<fronts::Hypothesis> out = hypotheses;
  const auto opened = [](const fronts::Hypothesis& x) { return x.why.rfind("opened", 0) == 0; };
  const KdTree map_tree(map.points);
  const auto intensity = fronts::intensities(map);
  const Eigen::Vector3d up = planes.up();
  register_scans::PairwiseParams align;
  align.icp.start_distance = 0.3;
  align.icp.height_band = 0.05;
  align.icp.curvature_band = 1.0;
  report.map_from_standpoint.assign(openings.size(), std::nullopt);
  report.handle.assign(openings.size(), -1);
  for (std::size_t index = 0; index < openings.size(); ++index) {
    const Opening& o = openings[index];
    if (!o.front.valid) {
      report.notes.push_back(o.name + ": " + o.front.why);
      continue;
    }
    // The scan before, registered to the map from its odometry guess; a 4 cm grid keeps its
    // shape at a fraction of the points (an interaction's scan is tilted slowly and dense).
    PointCloud dense;
    dense.points = o.before;
    PointCloud before = preprocess::voxel_grid(dense, 0.04);
    preprocess::estimate_normals(before, preprocess::NormalSearch::Knn, 20, 0.05);
    const auto pair = register_scans::align_pair(map, before, o.map_from_standpoint_guess, align, &map_tree);
    if (!pair.converged) {
      report.notes.push_back(o.name + ": the scan before did not register to the map (fitness " + std::to_string(pair.fitness).substr(0, 4) + ")");
      continue;
    }
    const Eigen::Isometry3d& map_from_stand = pair.target_from_source;
    report.map_from_standpoint[index] = map_from_stand;
    // The fixture pulled: the handle nearest the grasp.
    const Eigen::Vector3d grasp = map_from_stand * o.trajectory.front();
    int handle = -1;
    double nearest = 0.10;
    for (std::size_t h = 0; h < fixtures.handles.size(); ++h) {
      const auto& bar = fixtures.handles[h];
      const Eigen::Vector3d d = bar.b - bar.a;
      const double t = d.squaredNorm() > 0 ? std::clamp((grasp - bar.a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      const double dist = (grasp - (bar.a + t * d)).norm();
      if (dist < nearest) nearest = dist, handle = int(h);
    }
    // The measured front as it was closed, a rectangle in a front plane's frame.
    const auto outline = closed_outline(o);
    auto rectangle = [&](const PlaneFrame& frame, Eigen::Vector2d& low, Eigen::Vector2d& high) {
      low = Eigen::Vector2d::Constant(1e9), high = Eigen::Vector2d::Constant(-1e9);
      for (const auto& p : outline) {
        const Eigen::Vector2d q = frame.to_plane(map_from_stand * p);
        low = low.cwiseMin(q), high = high.cwiseMax(q);
      }
    };
    if (handle < 0) {
      // The bar grasped may be missing from the map (one of a wide drawer's two, seen too
      // sparsely): the front that moved is measured, so the map's handle inside its closed
      // outline, nearest the grasp, stands for it. Only a handle on a plane the outline lies on
      // (within 5 cm): a parallel front across the aisle projects the outline onto the same
      // rectangle (an IAS island drawer took the sink drawer opposite, 2.2 m away).
      Eigen::Vector3d outline_centre = Eigen::Vector3d::Zero();
      for (const auto& p : outline) outline_centre += map_from_stand * p;
      if (!outline.empty()) outline_centre /= double(outline.size());
      nearest = 1e9;
      for (std::size_t k = 0; k < fixtures.handles.size(); ++k) {
        const auto& bar = fixtures.handles[k];
        const Eigen::Vector4d& under = planes.planes[std::size_t(bar.front)].coefficients;
        if (outline.empty() || std::abs(under.head<3>().dot(outline_centre) + under.w()) >= 0.05) continue;
        Eigen::Vector2d low, high;
        rectangle(planes.planes[std::size_t(bar.front)].frame(up), low, high);
        const Eigen::Vector2d q = planes.planes[std::size_t(bar.front)].frame(up).to_plane(bar.centre());
        const bool on_it = (q.array() >= low.array()).all() && (q.array() <= high.array()).all();
        if (on_it && (bar.centre() - grasp).norm() < nearest) nearest = (bar.centre() - grasp).norm(), handle = int(k);
      }
    }
    // No handle of the map stands for it (too few laser points on a thin mesh bar): the front
    // that moved is measured all the same, and its closed outline lies on a front plane.
    const int plane_index = handle >= 0 ? fixtures.handles[std::size_t(handle)].front : front_plane_of(planes, outline, map_from_stand);
    if (plane_index < 0) {
      report.notes.push_back(o.name + ": no handle of the map within 10 cm of the grasp or on the front that moved, and no front plane under it");
      continue;
    }
    if (handle < 0) report.notes.push_back(o.name + ": no handle of the map on it; its front from the opening alone");
    report.handle[index] = handle;
    const PlaneFrame frame = planes.planes[std::size_t(plane_index)].frame(up);
    fronts::Hypothesis h;
    h.plane = plane_index;
    rectangle(frame, h.low, h.high);
    h.corners = {frame.from_plane(h.low), frame.from_plane({h.high.x(), h.low.y()}), frame.from_plane(h.high), frame.from_plane({h.low.x(), h.high.y()})};
    // Its fixtures: every handle and knob of that plane inside the rectangle; its points: the
    // plane's inside it.
    auto inside = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector2d q = frame.to_plane(p);
      return q.x() >= h.low.x() && q.x() <= h.high.x() && q.y() >= h.low.y() && q.y() <= h.high.y();
    };
    for (std::size_t k = 0; k < fixtures.handles.size(); ++k)
      if (fixtures.handles[k].front == plane_index && inside(fixtures.handles[k].centre())) h.fixtures.push_back(int(k));
    for (std::size_t k = 0; k < fixtures.knobs.size(); ++k)
      if (fixtures.knobs[k].front == plane_index && inside(fixtures.knobs[k].centre)) h.fixtures.push_back(int(fixtures.handles.size() + k));
    if (handle >= 0 && std::find(h.fixtures.begin(), h.fixtures.end(), handle) == h.fixtures.end()) h.fixtures.insert(h.fixtures.begin(), handle);
    std::vector<double> grey;
    for (auto i : planes.planes[std::size_t(plane_index)].inliers)
      if (inside(map.points[i].cast<double>())) h.points.push_back(i), grey.push_back(intensity[i]);
    const auto model = median_and_mad(grey);
    h.median = model.median;
    h.mad = model.mad;
    h.why = "opened (" + o.name + ")";
    // It replaces every hypothesis grown from the handle pulled.
    auto grown_from_it = [&](const fronts::Hypothesis& x) {
      return handle >= 0 && !opened(x) && std::find(x.fixtures.begin(), x.fixtures.end(), handle) != x.fixtures.end();
    };
    out.erase(std::remove_if(out.begin(), out.end(), grown_from_it), out.end());
    out.push_back(std::move(h));
    ++report.resolved;
  }
  // And every hypothesis whose fixtures all moved with opened fronts stands for nothing more: a
  // wide drawer's second handle grew a region of its own, and one colour region may hold the
  // second handles of two wide drawers, neither pulled (seed 4 of the generated kitchens).
  std::set<int> moved;
  for (const auto& x : out)
    if (opened(x)) moved.insert(x.fixtures.begin(), x.fixtures.end());
  auto explained = [&](const fronts::Hypothesis& x) {
    return !opened(x) && !x.fixtures.empty() && std::all_of(x.fixtures.begin(), x.fixtures.end(), [&](int f) { return moved.count(f) > 0; });
  };
  out.erase(std::remove_if(out.begin(), out.end(), explained), out.end());
  return out;
}

}  // namespace semap::interact
