#include "query.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "semap/common/error.hpp"

namespace semap::query {
namespace sm = semantic_map;
namespace {

double top_of(const sm::MapObject& o) {
  // The highest corner of the box.
  double top = -1e9;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1 ? 0.5 : -0.5) * o.extents.x(), (k & 2 ? 0.5 : -0.5) * o.extents.y(), (k & 4 ? 0.5 : -0.5) * o.extents.z());
    top = std::max(top, (o.pose * corner).z());
  }
  return top;
}

std::string names(const sm::SemanticMap& map, const std::vector<int>& objects) {
  std::string out;
  for (int i : objects) out += (out.empty() ? "" : ", ") + map.objects[std::size_t(i)].name;
  return out.empty() ? "none" : out;
}

}  // namespace

bool is_a(sm::ObjectType type, const std::string& name) {
  sm::superclass(name);  // checks the name
  for (std::string c = sm::to_string(type); !c.empty(); c = sm::superclass(c))
    if (c == name) return true;
  return false;
}

bool has_part_of_type(const sm::SemanticMap& map, int object, sm::ObjectType type) {
  for (int part : map.parts(object))
    if (map.objects[std::size_t(part)].type == type || has_part_of_type(map, part, type)) return true;
  return false;
}

Answers answer(const sm::SemanticMap& map, const std::string& asked_class, const Params& params) {
  Answers a;
  a.asked = asked_class;
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    const auto& o = map.objects[i];
    if (!asked_class.empty() && is_a(o.type, asked_class)) a.of_class.push_back(int(i));
    if (o.type == sm::ObjectType::Door) {
      int handles = 0;
      for (int part : map.parts(int(i))) handles += map.objects[std::size_t(part)].type == sm::ObjectType::Handle;
      if (handles >= 2) a.doors_with_several_handles.push_back(int(i));
    }
    if (is_a(o.type, "StorageConstruct") && has_part_of_type(map, int(i), sm::ObjectType::Handle) &&
        has_part_of_type(map, int(i), sm::ObjectType::ControlKnob))
      a.containers_with_handle_and_knob.push_back(int(i));
  }
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    const auto& s = map.objects[i];
    if (s.type != sm::ObjectType::CounterTop && s.type != sm::ObjectType::Table) continue;
    SurfaceAnswer answer;
    answer.object = int(i);
    const double height = top_of(s);
    const Eigen::Isometry3d to_surface = s.pose.inverse();
    for (std::size_t k = 0; k < map.objects.size(); ++k) {
      const auto& c = map.objects[k];
      if (!is_a(c.type, "StorageConstruct")) continue;
      const double top = top_of(c);
      const Eigen::Vector3d q = to_surface * c.pose.translation();
      if (top <= height + 0.01 && height - top <= params.below_reach && std::abs(q.x()) <= s.extents.x() / 2 + params.margin &&
          std::abs(q.y()) <= s.extents.y() / 2 + params.margin)
        answer.below.push_back(int(k));
    }
    answer.storage_below = !answer.below.empty();
    a.surfaces.push_back(std::move(answer));
  }
  return a;
}

nlohmann::ordered_json to_json(const sm::SemanticMap& map, const Answers& a) {
  using nlohmann::ordered_json;
  auto list = [&](const std::vector<int>& objects) {
    ordered_json out = ordered_json::array();
    for (int i : objects) out.push_back(map.objects[std::size_t(i)].name);
    return out;
  };
  ordered_json surfaces = ordered_json::array();
  for (const auto& s : a.surfaces) {
    const auto& o = map.objects[std::size_t(s.object)];
    surfaces.push_back({{"surface", o.name},
                        {"labelled", sm::to_string(o.type)},
                        {"storage_below", list(s.below)},
                        {"answer", s.storage_below ? "CounterTop" : "Table"},
                        {"agrees", (o.type == sm::ObjectType::CounterTop) == s.storage_below}});
  }
  ordered_json out = {{"doors_with_two_or_more_handles", list(a.doors_with_several_handles)},
                      {"containers_with_handle_and_knob", list(a.containers_with_handle_and_knob)},
                      {"horizontal_surfaces", surfaces}};
  if (!a.asked.empty()) out["class"] = {{"asked", a.asked}, {"objects", list(a.of_class)}};
  return out;
}

std::string to_table(const sm::SemanticMap& map, const Answers& a) {
  std::string out = "# Queries over the semantic map\n\n";
  if (!a.asked.empty()) {
    out += fmt::format("## Objects of class {} ({} with its subclasses)\n\n| object | type | part of | depth x width x height m | position m |\n|---|---|---|---|---|\n",
                       a.asked, a.of_class.size());
    for (int i : a.of_class) {
      const auto& o = map.objects[std::size_t(i)];
      const auto p = o.pose.translation();
      out += fmt::format("| {} | {} | {} | {:.3f} x {:.3f} x {:.3f} | {:.3f} {:.3f} {:.3f} |\n", o.name, sm::to_string(o.type),
                         o.parent >= 0 ? map.objects[std::size_t(o.parent)].name : "-", o.extents.x(), o.extents.y(), o.extents.z(), p.x(), p.y(), p.z());
    }
    out += "\n";
  }
  out += "## The paper's queries\n\n| query | answer |\n|---|---|\n";
  out += fmt::format("| doors with two or more handles (under-segmentation check) | {} |\n", names(map, a.doors_with_several_handles));
  out += fmt::format("| containers with both a handle and a knob | {} |\n\n", names(map, a.containers_with_handle_and_knob));
  out += "| horizontal surface | labelled | storage below | so it is a |\n|---|---|---|---|\n";
  for (const auto& s : a.surfaces) {
    const auto& o = map.objects[std::size_t(s.object)];
    out += fmt::format("| {} | {} | {} | {} |\n", o.name, sm::to_string(o.type), names(map, s.below), s.storage_below ? "CounterTop" : "Table");
  }
  return out;
}

}  // namespace semap::query
