#include "map_metrics.hpp"

#include <fmt/format.h>

#include <limits>
#include <map>
#include <optional>
#include <set>

#include "evaluate_common.hpp"
#include "query.hpp"
#include "semantic_map.hpp"
#include "semap/common/image.hpp"
#include "semap/common/plot.hpp"
#include "semap/common/raw_scan.hpp"
#include "surface_metrics.hpp"

namespace semap::evaluate {
namespace fs = std::filesystem;
namespace sm = semantic_map;
using nlohmann::json;

namespace {

constexpr double kFrontMatch = 0.05;  // m: a map front's centre this close to a truth front's box is on that front

// The container a truth front opens, as the simulator typed it from the model's structure
// (truth.json "container"; never from names). Unknown (a tall side-hinged door: a refrigerator's
// or a tall cupboard's) is left out of the type count.
std::optional<sm::ObjectType> truth_kind(const TruthBox& front) {
  if (front.container == "drawer" || (front.container.empty() && front.type == "drawer")) return sm::ObjectType::Drawer;
  if (front.container == "oven") return sm::ObjectType::Oven;
  if (front.container == "dishwasher") return sm::ObjectType::Dishwasher;
  if (front.container == "refrigerator") return sm::ObjectType::Refrigerator;
  if (front.container == "cupboard" || front.container.empty()) return sm::ObjectType::Cupboard;
  return std::nullopt;
}

bool is_front(const TruthBox& b) { return b.type == "drawer" || b.type == "door"; }

Eigen::Isometry3d box_pose(const TruthBox& b) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = b.rotation;
  pose.translation() = b.centre;
  return pose;
}

// A front's extents across its face: width (the more horizontal) and height (the more vertical)
// of the two axes that are not its depth: the box axis along `outward` (a drawer's box runs
// back along its opening; a door's is its thickness).
Eigen::Vector2d face_extents(const TruthBox& b, const Eigen::Vector3d& outward) {
  int thin = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(b.rotation.col(k).dot(outward)) > std::abs(b.rotation.col(thin).dot(outward))) thin = k;
  const int a = (thin + 1) % 3, c = (thin + 2) % 3;
  const int vertical = std::abs(b.rotation.col(a).z()) >= std::abs(b.rotation.col(c).z()) ? a : c, across = vertical == a ? c : a;
  return {b.extents[across], b.extents[vertical]};
}

// The truth's own objects as a semantic map: per front its container and the front as its Door,
// handles and knobs on their fronts (knobs of an appliance on its door's container), counter
// tops and tables. Names are the truth's ids; a container is named after its front.
sm::SemanticMap truth_map(const std::vector<TruthBox>& truth, std::map<std::string, std::string>& container_front) {
  sm::SemanticMap map;
  std::map<std::string, int> door_of, container_of;
  auto add = [&](const std::string& name, sm::ObjectType type, const TruthBox& b, int parent) {
    sm::MapObject o;
    o.name = name;
    o.type = type;
    o.pose = box_pose(b);
    o.extents = b.extents;
    o.parent = parent;
    map.objects.push_back(o);
    return int(map.objects.size()) - 1;
  };
  for (const auto& b : truth) {
    if (!is_front(b)) continue;
    const int c = add("container of " + b.id, truth_kind(b).value_or(sm::ObjectType::Cupboard), b, -1);
    container_front[map.objects[std::size_t(c)].name] = b.id;
    container_of[b.id] = c;
    door_of[b.id] = add(b.id, sm::ObjectType::Door, b, c);
  }
  for (const auto& b : truth) {
    if (b.type == "counter_top") add(b.id, sm::ObjectType::CounterTop, b, -1);
    if (b.type == "table") add(b.id, sm::ObjectType::Table, b, -1);
    if (b.type != "handle" && b.type != "knob") continue;
    int parent = door_of.count(b.parent) ? door_of[b.parent] : -1;
    if (parent < 0 && container_of.count(b.front))
      parent = container_of[b.front];  // an appliance's knob: its door's container
    add(b.id, b.type == "handle" ? sm::ObjectType::Handle : sm::ObjectType::ControlKnob, b, parent);
  }
  return map;
}

json summary(const std::vector<double>& v) { return {{"median", median(v)}, {"worst", worst(v)}}; }

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

int surface_over(const sm::MapObject& truth, const std::vector<const sm::MapObject*>& surfaces) {
  int best = -1;
  double best_height = std::numeric_limits<double>::infinity(), best_area = 0;
  const double top = (truth.pose * Eigen::Vector3d(0, 0, truth.extents.z() / 2)).z();
  for (std::size_t k = 0; k < surfaces.size(); ++k) {
    const auto& m = *surfaces[k];
    const Eigen::Vector3d q = truth.pose.inverse() * m.pose.translation();
    if (std::abs(q.x()) > truth.extents.x() / 2 || std::abs(q.y()) > truth.extents.y() / 2) continue;
    const double height = std::abs((m.pose * Eigen::Vector3d(0, 0, m.extents.z() / 2)).z() - top);
    const double area = m.extents.x() * m.extents.y();
    if (height > best_height + 1e-9 || (std::abs(height - best_height) <= 1e-9 && area <= best_area)) continue;
    best = int(k), best_height = height, best_area = area;
  }
  return best;
}

json map_metrics(const MapInputs& in) {
  sm::SemanticMap map = sm::read_semantic_map(in.map);
  const Eigen::Isometry3d world = world_from_map(in.poses, in.dataset);
  for (auto& o : map.objects) {
    o.pose = world * o.pose;
    o.joint.axis = world.linear() * o.joint.axis;
    o.joint.origin = world * o.joint.origin;
  }
  const auto truth = read_truth(in.dataset);
  std::map<std::string, std::string> container_front;
  const sm::SemanticMap truth_objects = truth_map(truth, container_front);

  // Counts per type: the map's against the truth's.
  std::map<std::string, std::pair<int, int>> counts;
  for (const auto& o : map.objects) ++counts[sm::to_string(o.type)].first;
  for (const auto& o : truth_objects.objects) ++counts[sm::to_string(o.type)].second;
  json count_rows = json::object();
  for (const auto& [type, c] : counts) count_rows[type] = {{"map", c.first}, {"truth", c.second}};

  // Map fronts (Door objects) to truth fronts by position and size, best first: the map front's
  // centre inside the truth front's box, its width and height each within half to twice the
  // truth's; the cost is the centres' distance across the face plus both size differences (a
  // front spanning three drawers is no match for the middle one).
  std::map<int, const TruthBox*> front_match;  // map object -> truth front
  {
    std::vector<std::tuple<double, int, const TruthBox*>> pairs;
    for (std::size_t i = 0; i < map.objects.size(); ++i) {
      const auto& f = map.objects[i];
      if (f.type != sm::ObjectType::Door) continue;
      const Eigen::Vector3d centre = f.pose.translation(), n = f.pose.linear().col(0);
      for (const auto& b : truth) {
        if (!is_front(b) || !b.contains(centre, kFrontMatch)) continue;
        const Eigen::Vector2d size = face_extents(b, n);
        const double w = f.extents.y(), h = f.extents.z();
        if (w < size.x() / 2 || w > 2 * size.x() || h < size.y() / 2 || h > 2 * size.y()) continue;
        const Eigen::Vector3d off = centre - b.centre;
        pairs.emplace_back((off - off.dot(n) * n).norm() + std::abs(w - size.x()) + std::abs(h - size.y()), int(i), &b);
      }
    }
    std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
    std::set<const TruthBox*> used;
    for (const auto& [d, i, b] : pairs)
      if (!front_match.count(i) && !used.count(b)) front_match[i] = b, used.insert(b);
  }
  // Containers through their front.
  json rows = json::array();
  int matched = 0, type_right = 0, type_known = 0, within = 0;
  std::vector<double> centre_cm, width_cm, height_cm;
  std::map<int, const TruthBox*> container_match;
  std::size_t truth_fronts = 0;
  for (const auto& b : truth) truth_fronts += is_front(b);
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    const auto& c = map.objects[i];
    if (!sm::is_container(c.type)) continue;
    int front = -1;
    for (int p : map.parts(int(i)))
      if (map.objects[std::size_t(p)].type == sm::ObjectType::Door) front = p;
    if (front < 0 || !front_match.count(front)) {
      rows.push_back({{"object", c.name}, {"type", sm::to_string(c.type)}, {"truth", nullptr}});
      continue;
    }
    const TruthBox& t = *front_match[front];
    container_match[int(i)] = &t;
    const auto& f = map.objects[std::size_t(front)];
    const Eigen::Vector2d true_face = face_extents(t, f.pose.linear().col(0));
    const double w = (f.extents.y() - true_face.x()) * 100, h = (f.extents.z() - true_face.y()) * 100;
    // The front's centre against the truth front's face centre: its box centre moved to its face.
    const Eigen::Vector3d face_centre = f.pose * Eigen::Vector3d(f.extents.x() / 2, 0, 0);
    const Eigen::Vector3d n = f.pose.linear().col(0);
    const Eigen::Vector3d off = face_centre - t.centre;
    const double in_plane = (off - off.dot(n) * n).norm() * 100;
    ++matched;
    const auto kind = truth_kind(t);
    type_known += kind.has_value();
    type_right += kind == c.type;
    within += std::abs(w) <= 2 && std::abs(h) <= 2;
    centre_cm.push_back(in_plane);
    width_cm.push_back(std::abs(w));
    height_cm.push_back(std::abs(h));
    rows.push_back({{"object", c.name},
                    {"type", sm::to_string(c.type)},
                    {"truth", t.id},
                    {"truth_type", kind ? sm::to_string(*kind) : "unknown"},
                    {"centre_error_cm", in_plane},
                    {"width_error_cm", w},
                    {"height_error_cm", h},
                    {"depth_m", c.extents.x()}});
  }
  // The fronts the scans saw (found, or 100 laser points on them): what no scan saw is
  // unobservable, not missed.
  const auto seen = object_points_all_scans(in.dataset);
  std::set<const TruthBox*> matched_fronts;
  for (const auto& [i, t] : front_match) matched_fronts.insert(t);
  int observable_fronts = 0;
  json unobservable_fronts = json::array();
  for (std::size_t k = 0; k < truth.size(); ++k) {
    if (!is_front(truth[k])) continue;
    if (seen.at(k) >= kObservableFrontPoints || matched_fronts.count(&truth[k])) ++observable_fronts;
    else unobservable_fronts.push_back(truth[k].id);
  }
  // Handles on the right front.
  // Right: truth handles with a map handle on their front (the pieces of one long bar count once).
  int handles_in_map = 0, handles_truth = 0, handles_false = 0;
  std::set<const TruthBox*> handles_on_their_front;
  for (const auto& b : truth) handles_truth += b.type == "handle";
  for (const auto& o : map.objects) {
    if (o.type != sm::ObjectType::Handle) continue;
    // On a truth handle: its centre inside the bar's box (a piece of a long bar counts).
    const TruthBox* nearest = nullptr;
    for (const auto& b : truth)
      if (b.type == "handle" && b.contains(o.pose.translation(), 0.03)) nearest = &b;
    if (!nearest) {
      ++handles_false;
      continue;
    }
    ++handles_in_map;
    if (o.parent >= 0 && front_match.count(o.parent) && front_match[o.parent]->id == nearest->parent)
      handles_on_their_front.insert(nearest);
  }
  const int handles_right = int(handles_on_their_front.size());
  // Horizontal surfaces: each truth counter top and table, the map's surface whose centre lies
  // in its footprint.
  const auto map_answers = query::answer(map, "", query::Params{});
  const auto truth_answers = query::answer(truth_objects, "", query::Params{});
  // What the laser saw of each: a surface no scan saw from above cannot be in any map.
  const auto top_points = top_face_points_best_scan(in.dataset);
  json surfaces = json::array();
  bool surfaces_equal = true, observable_equal = true;
  int observable_surfaces = 0, observable_within = 0;
  for (const auto& ts : truth_answers.surfaces) {
    const auto& t = truth_objects.objects[std::size_t(ts.object)];
    json row = {{"truth", t.name}, {"truth_type", sm::to_string(t.type)}, {"truth_answer", ts.storage_below ? "CounterTop" : "Table"}};
    const auto seen = top_points.find(t.name);
    row["top_face_points"] = seen == top_points.end() ? 0 : seen->second;
    row["observable"] = row["top_face_points"].get<std::size_t>() >= kObservableTopPoints;
    std::vector<const sm::MapObject*> candidates;
    for (const auto& ms : map_answers.surfaces) candidates.push_back(&map.objects[std::size_t(ms.object)]);
    if (const int best = surface_over(t, candidates); best >= 0) {
      const auto& ms = map_answers.surfaces[std::size_t(best)];
      const auto& m = *candidates[std::size_t(best)];
      const double height_error = (m.pose * Eigen::Vector3d(0, 0, m.extents.z() / 2)).z() -
                                  (t.pose * Eigen::Vector3d(0, 0, t.extents.z() / 2)).z();
      Eigen::Vector2d true_size(t.extents.x(), t.extents.y()), size(m.extents.x(), m.extents.y());
      if (true_size.x() > true_size.y()) std::swap(true_size.x(), true_size.y());
      if (size.x() > size.y()) std::swap(size.x(), size.y());
      row["map"] = m.name;
      row["map_answer"] = ms.storage_below ? "CounterTop" : "Table";
      row["depth_error_cm"] = (size.x() - true_size.x()) * 100;
      row["width_error_cm"] = (size.y() - true_size.y()) * 100;
      row["height_error_cm"] = height_error * 100;
    }
    const bool equal = row.contains("map_answer") && row["map_answer"] == row["truth_answer"];
    surfaces_equal &= equal;
    if (row["observable"].get<bool>()) {
      ++observable_surfaces;
      observable_equal &= equal;
      observable_within += row.contains("depth_error_cm") && std::abs(row["depth_error_cm"].get<double>()) <= 2 &&
                           std::abs(row["width_error_cm"].get<double>()) <= 2;
    }
    surfaces.push_back(row);
  }
  // The other two queries, answers as truth fronts.
  auto as_fronts = [&](const std::vector<int>& objects, bool containers) {
    std::vector<std::string> out;
    for (int i : objects) {
      int front = i;
      if (containers)
        for (int p : map.parts(i))
          if (map.objects[std::size_t(p)].type == sm::ObjectType::Door) front = p;
      out.push_back(front_match.count(front) ? front_match[front]->id : "(" + map.objects[std::size_t(i)].name + ", no truth front)");
    }
    return sorted(out);
  };
  std::vector<std::string> truth_several, truth_knob;
  for (int i : truth_answers.doors_with_several_handles) truth_several.push_back(truth_objects.objects[std::size_t(i)].name);
  for (int i : truth_answers.containers_with_handle_and_knob) truth_knob.push_back(container_front[truth_objects.objects[std::size_t(i)].name]);
  const auto map_several = as_fronts(map_answers.doors_with_several_handles, false), map_knob = as_fronts(map_answers.containers_with_handle_and_knob, true);
  truth_several = sorted(truth_several);
  truth_knob = sorted(truth_knob);
  return {{"counts", count_rows},
          {"containers",
           {{"truth_fronts", truth_fronts},
            {"observable_fronts", observable_fronts},
            {"unobservable_fronts", unobservable_fronts},
            {"matched", matched},
            {"type_known", type_known},
            {"type_right", type_right},
            {"extents_within_2cm", within},
            {"centre_error_cm", summary(centre_cm)},
            {"width_error_cm", summary(width_cm)},
            {"height_error_cm", summary(height_cm)},
            {"rows", rows}}},
          {"handles",
           {{"truth", handles_truth},
            {"in_map", handles_in_map},
            {"on_the_right_front", handles_right},
            {"on_no_truth_handle", handles_false}}},
          {"surfaces", surfaces},
          {"queries",
           {{"doors_with_two_or_more_handles",
             {{"map", map_several}, {"truth", truth_several}, {"equal", map_several == truth_several}}},
            {"containers_with_handle_and_knob",
             {{"map", map_knob}, {"truth", truth_knob}, {"equal", map_knob == truth_knob}}},
            {"counter_tops_and_tables", {{"equal", surfaces_equal}, {"equal_where_observable", observable_equal}}}}},
          {"observable_surfaces", {{"truth", observable_surfaces}, {"within_2cm", observable_within}}},
          {"missing", map.missing},
          {"world_from_map", matrix_row_major(world)}};
}

Image map_over_truth(const MapInputs& in) {
  sm::SemanticMap map = sm::read_semantic_map(in.map);
  const Eigen::Isometry3d world = world_from_map(in.poses, in.dataset);
  const auto truth = read_truth(in.dataset);
  // Footprints from above: a box's corners' convex hull in x, y.
  auto footprint = [](const std::array<Eigen::Vector3d, 8>& corners) {
    std::vector<Eigen::Vector2d> xy;
    for (const auto& c : corners) xy.push_back(c.head<2>());
    return convex_hull(xy);
  };
  std::vector<std::vector<Eigen::Vector2d>> truth_prints, map_prints;
  std::vector<std::uint32_t> map_colours;
  Eigen::AlignedBox2d box;
  for (const auto& b : truth) {
    if (b.type != "drawer" && b.type != "door" && b.type != "counter_top" && b.type != "table" && b.type != "appliance") continue;
    truth_prints.push_back(footprint(b.corners()));
    for (const auto& q : truth_prints.back()) box.extend(q);
  }
  for (const auto& o : map.objects) {
    const bool container = sm::is_container(o.type), surface = o.type == sm::ObjectType::CounterTop || o.type == sm::ObjectType::Table;
    if (!container && !surface) continue;
    TruthBox b;
    const Eigen::Isometry3d pose = world * o.pose;
    b.centre = pose.translation(), b.rotation = pose.linear(), b.extents = o.extents;
    map_prints.push_back(footprint(b.corners()));
    map_colours.push_back(surface ? palette_colour(2) : palette_colour(0));
    for (const auto& q : map_prints.back()) box.extend(q);
  }
  if (box.isEmpty()) box.extend(Eigen::Vector2d::Zero()).extend(Eigen::Vector2d::Ones());
  const double scale = std::min(200.0, 900.0 / std::max(box.sizes().maxCoeff(), 0.1));
  const int w = int(box.sizes().x() * scale) + 40, h = int(box.sizes().y() * scale) + 40;
  Image image = blank_image(w, h);
  auto px = [&](const Eigen::Vector2d& q) { return Eigen::Vector2d(20 + (q.x() - box.min().x()) * scale, h - 20 - (q.y() - box.min().y()) * scale); };
  auto outline = [&](const std::vector<Eigen::Vector2d>& polygon, std::uint32_t colour, int thickness) {
    for (std::size_t i = 0; i < polygon.size(); ++i) {
      const auto a = px(polygon[i]), b = px(polygon[(i + 1) % polygon.size()]);
      draw_line(image, a.x(), a.y(), b.x(), b.y(), colour, thickness);
    }
  };
  for (const auto& p : truth_prints) outline(p, 0xBBBBBB, 6);  // the truth wide and grey, the map thin over it
  for (std::size_t k = 0; k < map_prints.size(); ++k) outline(map_prints[k], map_colours[k], 2);
  return image;
}

std::string map_report(const json& m) {
  const auto& c = m.at("containers");
  std::string out = fmt::format(
      "# The semantic map against the simulator's truth\n\n{} of {} truth fronts ({} observable: found, or {} laser points on "
      "them in the scans) have their container in the map, {} of the right type (of {} whose type the model's structure tells); "
      "front centre {:.1f} cm median, {:.1f} worst; width {:.1f} / {:.1f} cm, height {:.1f} / {:.1f} cm; {} with width "
      "and height within 2 cm. "
      "Handle objects on a truth handle: {} (truth: {} handles), {} of them on the right front, {} on none.\n\n",
      c.at("matched").get<int>(), c.at("truth_fronts").get<int>(), c.value("observable_fronts", c.at("truth_fronts").get<int>()),
      kObservableFrontPoints, c.at("type_right").get<int>(),
      c.value("type_known", c.at("matched").get<int>()), c.at("centre_error_cm").at("median").get<double>(),
      c.at("centre_error_cm").at("worst").get<double>(), c.at("width_error_cm").at("median").get<double>(),
      c.at("width_error_cm").at("worst").get<double>(), c.at("height_error_cm").at("median").get<double>(),
      c.at("height_error_cm").at("worst").get<double>(), c.at("extents_within_2cm").get<int>(),
      m.at("handles").at("in_map").get<int>(), m.at("handles").at("truth").get<int>(),
      m.at("handles").at("on_the_right_front").get<int>(), m.at("handles").at("on_no_truth_handle").get<int>());
  out += "## Objects per type\n\n| type | map | truth |\n|---|---|---|\n";
  for (const auto& [type, n] : m.at("counts").items()) out += fmt::format("| {} | {} | {} |\n", type, n.at("map").get<int>(), n.at("truth").get<int>());
  out += "\n## The paper's queries, on the map and on the truth's objects\n\n| query | map | truth | equal |\n|---|---|---|---|\n";
  for (const char* q : {"doors_with_two_or_more_handles", "containers_with_handle_and_knob"}) {
    const auto& a = m.at("queries").at(q);
    auto join = [](const json& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : ", ") + x.get<std::string>();
      return s.empty() ? std::string("none") : s;
    };
    out += fmt::format("| {} | {} | {} | {} |\n", q, join(a.at("map")), join(a.at("truth")), a.at("equal").get<bool>() ? "yes" : "no");
  }
  out += "\n| truth surface | its answer | map surface | map's answer | depth / width / height error cm |\n|---|---|---|---|---|\n";
  for (const auto& s : m.at("surfaces"))
    out += fmt::format("| {} | {} | {} | {} | {} |\n", s.at("truth").get<std::string>(), s.at("truth_answer").get<std::string>(),
                       s.contains("map")           ? s.at("map").get<std::string>()
                       : s.value("observable", true) ? std::string("not found")
                                                     : fmt::format("not found: never seen from above ({} laser points on its top)", s.value("top_face_points", 0)),
                       s.contains("map_answer") ? s.at("map_answer").get<std::string>() : "-",
                       s.contains("depth_error_cm") ? fmt::format("{:.1f} / {:.1f} / {:.1f}", s.at("depth_error_cm").get<double>(),
                                                                  s.at("width_error_cm").get<double>(), s.at("height_error_cm").get<double>())
                                                    : "-");
  if (m.contains("observable_surfaces"))
    out += fmt::format("\nCounter tops and tables the laser saw from above ({} points or more on the top in one scan): {}, of them {} with depth and width "
                       "within 2 cm; the counter-top-or-table query over them is {} the truth's.\n",
                       kObservableTopPoints, m.at("observable_surfaces").at("truth").get<int>(), m.at("observable_surfaces").at("within_2cm").get<int>(),
                       m.at("queries").at("counter_tops_and_tables").value("equal_where_observable", false) ? "as" : "not as");
  out += "\n## Containers\n\n| object | type | truth front | truth type | centre error cm | width / height error cm | depth m |\n|---|---|---|---|---|---|---|\n";
  for (const auto& r : m.at("containers").at("rows")) {
    if (r.at("truth").is_null()) {
      out += fmt::format("| {} | {} | none | - | - | - | - |\n", r.at("object").get<std::string>(), r.at("type").get<std::string>());
      continue;
    }
    out += fmt::format("| {} | {} | {} | {} | {:.1f} | {:.1f} / {:.1f} | {:.3f} |\n", r.at("object").get<std::string>(), r.at("type").get<std::string>(),
                       r.at("truth").get<std::string>(), r.at("truth_type").get<std::string>(), r.at("centre_error_cm").get<double>(),
                       r.at("width_error_cm").get<double>(), r.at("height_error_cm").get<double>(), r.at("depth_m").get<double>());
  }
  if (c.contains("unobservable_fronts") && !c.at("unobservable_fronts").empty())
    out += "\nFronts no scan saw (unobservable, neither found nor missed): " + c.at("unobservable_fronts").dump() + ".\n";
  out += "\n## Missing from the map\n\n";
  for (const auto& line : m.at("missing")) out += "- " + line.get<std::string>() + "\n";
  return out;
}

}  // namespace semap::evaluate
