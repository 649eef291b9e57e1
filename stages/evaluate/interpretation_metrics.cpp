#include "interpretation_metrics.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

#include "fixtures.hpp"
#include "fronts.hpp"
#include "plane_set.hpp"
#include "registration_metrics.hpp"
#include "evaluate_common.hpp"
#include "surface_metrics.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/raw_scan.hpp"

namespace semap::evaluate {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<TruthBox> read_truth(const fs::path& dataset) {
  const fs::path path = dataset / "truth.json";
  const json truth = truth_json(dataset);
  std::vector<TruthBox> boxes;
  try {
    for (const auto& o : truth.at("objects")) {
      TruthBox b;
      b.id = o.at("id").get<std::string>();
      b.type = o.at("type").get<std::string>();
      b.parent = o.at("parent").is_null() ? std::string() : o.at("parent").get<std::string>();
      b.container = o.value("container", std::string());
      if (o.contains("front") && o.at("front").is_string()) b.front = o.at("front").get<std::string>();
      const auto& box = o.at("box");
      for (int i = 0; i < 3; ++i) {
        b.centre[i] = box.at("centre").at(i).get<double>();
        b.extents[i] = box.at("extents").at(i).get<double>();
        for (int j = 0; j < 3; ++j) b.rotation(i, j) = box.at("rotation").at(i).at(j).get<double>();
      }
      boxes.push_back(b);
    }
  } catch (const json::exception& e) {
    throw InputError(path.string(), std::string("objects are not as documented: ") + e.what());
  }
  return boxes;
}

// The world from the map: the first scan's true pose against its pose in the map.
Eigen::Isometry3d world_from_map(const fs::path& poses, const fs::path& dataset) {
  const ScanPoses r = read_scan_poses(poses);  // registration's or SLAM's
  if (r.names.empty()) throw InputError(poses.string(), "has no scans");
  const fs::path file = dataset / "truth" / (r.names.front() + ".h5");
  const auto pose = H5File::open_read(file).read<double>("/true_pose").data;
  if (pose.size() != 3) throw InputError(file.string(), "/true_pose is not x, y, yaw");
  return planar_isometry(pose[0], pose[1], pose[2]) * r.map_from_scan.front().inverse();
}


namespace {

// Detections matched one to one to truth objects, nearest pairs first: a detection whose centre
// is within `radius` of the true bar (or knob centre) in the front plane and within
// kDepthTolerance of it in depth.
constexpr double kDepthTolerance = 0.05;  // m
struct Detection {
  Eigen::Vector3d centre, normal;
};
json match_fixtures(const std::vector<Detection>& found, const std::vector<const TruthBox*>& truth, double radius) {
  struct Pair {
    double in_plane, full;
    std::size_t d, t;
  };
  std::vector<Pair> pairs;
  for (std::size_t d = 0; d < found.size(); ++d)
    for (std::size_t t = 0; t < truth.size(); ++t) {
      // A detection matches when its centre lies on the true bar (a piece of a long bar still
      // finds it); its error is then measured centre to centre.
      const TruthBox& box = *truth[t];
      int longest = 0;
      for (int k = 1; k < 3; ++k)
        if (box.extents[k] > box.extents[longest]) longest = k;
      const Eigen::Vector3d axis = box.rotation.col(longest);
      const double half = box.extents[longest] / 2;
      const Eigen::Vector3d on_bar = box.centre + std::clamp(axis.dot(found[d].centre - box.centre), -half, half) * axis;
      const Eigen::Vector3d off_bar = found[d].centre - on_bar;
      if ((off_bar - off_bar.dot(found[d].normal) * found[d].normal).norm() > radius) continue;
      const Eigen::Vector3d diff = found[d].centre - truth[t]->centre;
      const double in_plane = (diff - diff.dot(found[d].normal) * found[d].normal).norm();
      // The depth off the front is bounded too: the same spot on a front across the room is not a match.
      if (std::abs(diff.dot(found[d].normal)) <= kDepthTolerance) pairs.push_back({in_plane, diff.norm(), d, t});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.in_plane < b.in_plane || (a.in_plane == b.in_plane && a.d < b.d); });
  std::vector<char> used_d(found.size(), 0), used_t(truth.size(), 0);
  std::vector<double> in_plane_cm, full_cm;
  json matches = json::array();
  for (const auto& p : pairs) {
    if (used_d[p.d] || used_t[p.t]) continue;
    used_d[p.d] = used_t[p.t] = 1;
    matches.push_back({{"object", truth[p.t]->id}, {"detection", p.d}, {"error_cm", p.in_plane * 100}});
    in_plane_cm.push_back(p.in_plane * 100);
    full_cm.push_back(p.full * 100);
  }
  json missed = json::array(), false_found = json::array(), detections = json::array();
  for (const auto& f : found) detections.push_back({f.centre.x(), f.centre.y(), f.centre.z()});
  for (std::size_t t = 0; t < truth.size(); ++t)
    if (!used_t[t]) missed.push_back(truth[t]->id);
  for (std::size_t d = 0; d < found.size(); ++d)
    if (!used_d[d]) false_found.push_back({found[d].centre.x(), found[d].centre.y(), found[d].centre.z()});
  const double matched = double(in_plane_cm.size());
  return {{"truth", truth.size()}, {"found", found.size()}, {"matched", in_plane_cm.size()},
          // undefined where nothing was found (precision) or nothing is there (recall): null, not 1
          {"precision", found.empty() ? json() : json(matched / double(found.size()))},
          {"recall", truth.empty() ? json() : json(matched / double(truth.size()))},
          {"centre_error_cm", {{"median", median(in_plane_cm)}, {"worst", worst(in_plane_cm)}}},
          {"centre_error_3d_cm", {{"median", median(full_cm)}, {"worst", worst(full_cm)}}}, {"missed", missed}, {"false", false_found},
          {"matches", matches}, {"detections_world", detections}};
}

}  // namespace

json interpretation_metrics(const InterpretationInputs& in, const InterpretationParams& params) {
  const auto truth = read_truth(in.dataset);
  const Eigen::Isometry3d world = world_from_map(in.poses, in.dataset);
  const auto planes = planes::read_plane_set(in.planes);
  const Eigen::Vector3d up = world.linear() * planes.up();
  auto world_plane = [&](const planes::Plane& p) {
    const Eigen::Vector3d n = world.linear() * p.coefficients.head<3>().normalized();
    const Eigen::Vector3d on = world * Eigen::Vector3d(-p.coefficients[3] / p.coefficients.head<3>().norm() * p.coefficients.head<3>().normalized());
    return PlaneFrame(Eigen::Vector4d(n.x(), n.y(), n.z(), -n.dot(on)), up);
  };
  json out;
  // Planes: for each truth surface of a plane's kind, the largest plane whose centroid is in it.
  json plane_rows = json::array();
  std::map<std::string, std::vector<double>> normal_errors;
  std::map<std::string, std::array<int, 3>> per_type;  // truth, found, labelled right
  for (const auto& box : truth) {
    if (box.type != "floor" && box.type != "ceiling" && box.type != "wall" && box.type != "counter_top" && box.type != "table" &&
        box.type != "shelf")
      continue;
    int best = -1;
    // The plane must lie on the box's face its normal looks out of (a floor is not a table's
    // underside even where the table's box reaches down to it).
    auto on_seen_face = [&](const planes::Plane& p) {
      const Eigen::Vector3d n = world_plane(p).normal, c = world * p.centroid;
      int k = 0;
      for (int j = 1; j < 3; ++j)
        if (std::abs(n.dot(box.rotation.col(j))) > std::abs(n.dot(box.rotation.col(k)))) k = j;
      const Eigen::Vector3d axis = box.rotation.col(k) * (n.dot(box.rotation.col(k)) >= 0 ? 1.0 : -1.0);
      const double face = axis.dot(box.centre) + box.extents[k] / 2;
      return box.contains(c, params.plane_margin) && std::abs(axis.dot(c) - face) <= params.plane_margin;
    };
    for (std::size_t i = 0; i < planes.planes.size(); ++i)
      if (on_seen_face(planes.planes[i]) &&
          (best < 0 || planes.planes[i].inliers.size() > planes.planes[std::size_t(best)].inliers.size()))
        best = int(i);
    auto& counts = per_type[box.type];
    ++counts[0];
    json row = {{"object", box.id}, {"type", box.type}, {"found", best >= 0}};
    if (best >= 0) {
      const auto& p = planes.planes[std::size_t(best)];
      const Eigen::Vector3d n = world_plane(p).normal;
      double cos_best = 0;
      for (int k = 0; k < 3; ++k) cos_best = std::max(cos_best, std::abs(n.dot(box.rotation.col(k))));
      const double error_deg = std::acos(std::min(1.0, cos_best)) * 180 / M_PI;
      const std::string label = planes::to_string(p.label);
      ++counts[1];
      counts[2] += label == box.type;
      normal_errors[box.type].push_back(error_deg);
      row.update({{"plane", best}, {"label", label}, {"right", label == box.type}, {"normal_error_deg", error_deg}});
    }
    plane_rows.push_back(row);
  }
  json plane_summary = json::object();
  for (const auto& [type, c] : per_type)
    plane_summary[type] = {{"truth", c[0]}, {"found", c[1]}, {"labelled_right", c[2]}, {"normal_error_deg_median", median(normal_errors[type])},
                           {"normal_error_deg_worst", worst(normal_errors[type])}};
  json labels = json::object();
  for (const auto& p : planes.planes) labels[planes::to_string(p.label)] = labels.value(planes::to_string(p.label), 0) + 1;
  out["planes"] = {{"summary", plane_summary}, {"objects", plane_rows}, {"labels_found", labels}, {"planes", planes.planes.size()}};
  if (in.fixtures.empty()) return out;

  const auto fixtures = fixtures::read_fixture_set(in.fixtures);
  std::vector<const TruthBox*> truth_handles, truth_knobs;
  for (const auto& box : truth) {
    if (box.type == "handle") truth_handles.push_back(&box);
    if (box.type == "knob") truth_knobs.push_back(&box);
  }
  auto normal_of = [&](int front) { return world_plane(planes.planes.at(std::size_t(front))).normal; };
  std::vector<Detection> handles, knobs;
  for (const auto& h : fixtures.handles) handles.push_back({world * h.centre(), normal_of(h.front)});
  for (const auto& k : fixtures.knobs) knobs.push_back({world * k.centre, normal_of(k.front)});
  out["handles"] = match_fixtures(handles, truth_handles, params.handle_match);
  out["knobs"] = match_fixtures(knobs, truth_knobs, params.knob_match);
  // What no scan saw well enough to find is listed as unobservable, never as missed.
  const auto seen = object_points_all_scans(in.dataset);
  for (const auto& [kind, boxes] : {std::pair{"handles", &truth_handles}, std::pair{"knobs", &truth_knobs}}) {
    json& f = out[kind];
    std::set<std::string> matched;
    for (const auto& m : f.at("matches")) matched.insert(m.at("object").get<std::string>());
    int observable = 0, observable_matched = 0;
    json unobservable = json::array();
    for (const TruthBox* b : *boxes) {
      const std::size_t points = seen.at(std::size_t(b - truth.data()));
      if (points < kObservableFixturePoints && !matched.count(b->id)) {
        unobservable.push_back(b->id);
        continue;
      }
      ++observable;
      observable_matched += matched.count(b->id) > 0;
    }
    f["observable"] = observable;
    f["observable_matched"] = observable_matched;
    f["recall_observable"] = observable == 0 ? json() : json(double(observable_matched) / observable);
    f["unobservable"] = unobservable;
    json missed = json::array();
    for (const auto& id : f.at("missed"))
      if (std::find(unobservable.begin(), unobservable.end(), id) == unobservable.end()) missed.push_back(id);
    f["missed"] = missed;
  }
  if (in.hypotheses.empty()) return out;

  // Fronts: each truth door or drawer against the hypothesis rectangle that overlaps it most,
  // both seen straight on in the hypothesis' plane.
  const auto hypotheses = fronts::read_hypotheses(in.hypotheses);
  json front_rows = json::array();
  std::vector<double> ious;
  int good = 0, fronts_total = 0;
  for (const auto& box : truth) {
    if (box.type != "drawer" && box.type != "door") continue;
    ++fronts_total;
    double best_iou = 0, width_error = 0, height_error = 0;
    int best = -1;
    for (std::size_t i = 0; i < hypotheses.size(); ++i) {
      const auto& h = hypotheses[i];
      const PlaneFrame frame = world_plane(planes.planes.at(std::size_t(h.plane)));
      double nearest = 1e9, farthest = -1e9;
      Eigen::Vector2d tlo = Eigen::Vector2d::Constant(1e9), thi = Eigen::Vector2d::Constant(-1e9);
      for (const auto& c : box.corners()) {
        const double d = frame.distance(c);
        nearest = std::min(nearest, d), farthest = std::max(farthest, d);
        tlo = tlo.cwiseMin(frame.to_plane(c)), thi = thi.cwiseMax(frame.to_plane(c));
      }
      if (nearest > 0.05 || farthest < -0.05) continue;  // the front is not in this plane
      Eigen::Vector2d hlo = Eigen::Vector2d::Constant(1e9), hhi = Eigen::Vector2d::Constant(-1e9);
      for (const auto& c : h.corners) hlo = hlo.cwiseMin(frame.to_plane(world * c)), hhi = hhi.cwiseMax(frame.to_plane(world * c));
      const Eigen::Vector2d overlap = (thi.cwiseMin(hhi) - tlo.cwiseMax(hlo)).cwiseMax(0.0);
      const double inter = overlap.prod();
      const double iou = inter / ((thi - tlo).prod() + (hhi - hlo).prod() - inter);
      if (iou > best_iou) {
        best_iou = iou, best = int(i);
        width_error = (hhi - hlo).x() - (thi - tlo).x();
        height_error = (hhi - hlo).y() - (thi - tlo).y();
      }
    }
    ious.push_back(best_iou);
    const bool within = best >= 0 && best_iou >= 0.9 && std::abs(width_error) <= 0.02 && std::abs(height_error) <= 0.02;
    good += within;
    json row = {{"object", box.id}, {"type", box.type}, {"best_iou", best_iou}};
    if (best >= 0)
      row.update({{"hypothesis", best}, {"width_error_cm", width_error * 100}, {"height_error_cm", height_error * 100},
                  {"ambiguous", hypotheses[std::size_t(best)].ambiguous}, {"fixtures", hypotheses[std::size_t(best)].fixtures.size()}});
    front_rows.push_back(row);
  }
  int ambiguous = 0;
  json reasons = json::object();
  for (const auto& h : hypotheses)
    if (h.ambiguous) ++ambiguous, reasons[h.why] = reasons.value(h.why, 0) + 1;
  out["fronts"] = {{"truth", fronts_total}, {"hypotheses", hypotheses.size()}, {"ambiguous", ambiguous}, {"ambiguous_why", reasons},
                   {"iou_median", median(ious)},
                   {"within_target", good}, {"objects", front_rows}};
  return out;
}

std::string interpretation_report(const json& m) {
  std::string out = "# Planes, fixtures and fronts against the simulator's truth\n\n## Planes\n\n"
                    "| truth type | objects | found | labelled right | normal error deg median / worst |\n|---|---|---|---|---|\n";
  for (const auto& [type, s] : m.at("planes").at("summary").items())
    out += fmt::format("| {} | {} | {} | {} | {:.2f} / {:.2f} |\n", type, s.at("truth").get<int>(), s.at("found").get<int>(),
                       s.at("labelled_right").get<int>(), s.at("normal_error_deg_median").get<double>(), s.at("normal_error_deg_worst").get<double>());
  for (const char* kind : {"handles", "knobs"}) {
    if (!m.contains(kind)) continue;
    const auto& f = m.at(kind);
    auto ratio = [](const json& v, const char* undefined) { return v.is_null() ? std::string(undefined) : fmt::format("{:.2f}", v.get<double>()); };
    out += fmt::format("\n## {}\n\n{} in the truth ({} observable: found, or {} or more laser points on it in the scans), {} found, {} matched "
                       "({} of the observable): precision {}, recall {} ({} over the observable); centre error in the front plane "
                       "{:.2f} cm median, {:.2f} cm worst ({:.2f} / {:.2f} cm in 3D).\n",
                       std::string(kind) == "handles" ? "Handles" : "Knobs", f.at("truth").get<int>(), f.value("observable", f.at("truth").get<int>()),
                       kObservableFixturePoints, f.at("found").get<int>(), f.at("matched").get<int>(),
                       f.value("observable_matched", f.at("matched").get<int>()), ratio(f.at("precision"), "undefined (none found)"),
                       ratio(f.at("recall"), "undefined (none in the truth)"),
                       ratio(f.value("recall_observable", json()), "undefined (none observable)"),
                       f.at("centre_error_cm").at("median").get<double>(), f.at("centre_error_cm").at("worst").get<double>(),
                       f.at("centre_error_3d_cm").at("median").get<double>(), f.at("centre_error_3d_cm").at("worst").get<double>());
    if (!f.at("missed").empty()) out += "Missed: " + f.at("missed").dump() + ".\n";
    if (f.contains("unobservable") && !f.at("unobservable").empty())
      out += "Unobservable (neither found nor missed): " + f.at("unobservable").dump() + ".\n";
  }
  if (m.contains("fronts")) {
    const auto& f = m.at("fronts");
    std::string why;
    for (const auto& [reason, count] : f.at("ambiguous_why").items()) why += (why.empty() ? "" : "; ") + std::to_string(count.get<int>()) + " " + reason;
    out += fmt::format("\n## Fronts\n\n{} doors and drawers in the truth, {} hypotheses ({} ambiguous{}); median best IoU {:.2f}; {} with IoU >= 0.9 "
                       "and width and height within 2 cm.\n\n| front | type | best IoU | width error cm | height error cm | ambiguous | fixtures |\n"
                       "|---|---|---|---|---|---|---|\n",
                       f.at("truth").get<int>(), f.at("hypotheses").get<int>(), f.at("ambiguous").get<int>(), why.empty() ? "" : ": " + why,
                       f.at("iou_median").get<double>(), f.at("within_target").get<int>());
    for (const auto& r : f.at("objects")) {
      if (!r.contains("hypothesis")) {
        out += fmt::format("| {} | {} | 0 | - | - | - | - |\n", r.at("object").get<std::string>(), r.at("type").get<std::string>());
        continue;
      }
      out += fmt::format("| {} | {} | {:.2f} | {:.1f} | {:.1f} | {} | {} |\n", r.at("object").get<std::string>(), r.at("type").get<std::string>(),
                         r.at("best_iou").get<double>(), r.at("width_error_cm").get<double>(), r.at("height_error_cm").get<double>(),
                         r.at("ambiguous").get<bool>() ? "yes" : "no", r.at("fixtures").get<int>());
    }
  }
  return out;
}

}  // namespace semap::evaluate
