#include "assemble.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/geometry.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/text.hpp"
#include "semap/common/union_find.hpp"

namespace semap::semantic_map {
namespace {

// A box frame from its outward depth direction and up: x out of the furniture, z up.
Eigen::Isometry3d box_pose(const Eigen::Vector3d& centre, const Eigen::Vector3d& outward, const Eigen::Vector3d& up) {
  Eigen::Vector3d z = (up - up.dot(outward) * outward).normalized();
  if (!z.allFinite() || z.norm() < 0.5) z = outward.unitOrthogonal();
  const Eigen::Vector3d x = outward.normalized(), y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() << x, y, z;
  pose.translation() = centre;
  return pose;
}

std::string lower_name(ObjectType type) {
  const std::string t = to_string(type);
  std::string out;
  for (char c : t) {
    if (std::isupper(static_cast<unsigned char>(c)) && !out.empty()) out += '_';
    out += char(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

struct Builder {
  SemanticMap map;
  std::map<ObjectType, int> counts;
  int add(ObjectType type, const Eigen::Isometry3d& pose, const Eigen::Vector3d& extents, int parent, const std::string& evidence) {
    MapObject o;
    o.type = type;
    o.name = lower_name(type) + "_" + std::to_string(counts[type]++);
    o.pose = pose;
    o.extents = extents;
    o.parent = parent;
    o.evidence = evidence;
    map.objects.push_back(std::move(o));
    return int(map.objects.size()) - 1;
  }
};

bool grown_overlap(const Eigen::Vector2d& lo_a, const Eigen::Vector2d& hi_a, const Eigen::Vector2d& lo_b, const Eigen::Vector2d& hi_b, double d) {
  return lo_a.x() - d <= hi_b.x() && lo_b.x() - d <= hi_a.x() && lo_a.y() - d <= hi_b.y() && lo_b.y() - d <= hi_a.y();
}

// A horizontal surface's box from its outline along the room's directions (lo, hi in e0, e1)
// at `height`: depth along the shorter side, width along the longer, z up whichever way the
// face looks; the slab lies below a top, above a ceiling.
std::pair<Eigen::Isometry3d, Eigen::Vector3d> horizontal_box(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double height, bool facing_up,
                                                             const Eigen::Vector3d& e0, const Eigen::Vector3d& e1, const Eigen::Vector3d& up,
                                                             double thickness) {
  const Eigen::Vector2d mid = (lo + hi) / 2, size = hi - lo;
  const Eigen::Vector3d centre = mid.x() * e0 + mid.y() * e1 + height * up;
  const bool first_short = size.x() <= size.y();
  const Eigen::Isometry3d pose = box_pose(centre + (facing_up ? -1.0 : 1.0) * thickness / 2 * up, first_short ? e0 : e1, up);
  return {pose, {first_short ? size.x() : size.y(), first_short ? size.y() : size.x(), thickness}};
}

// A container (not yet part of anything) stands under a horizontal surface's box: its top at
// most `reach` below the surface's, its centre inside the surface's outline grown by 5 cm.
bool stands_under(const MapObject& container, const MapObject& surface, const Eigen::Vector3d& up, double reach) {
  if (!is_container(container.type) || container.parent >= 0) return false;
  const double height = up.dot(surface.pose.translation()) + surface.extents.z() / 2;
  const double container_top = up.dot(container.pose.translation()) + container.extents.z() / 2;
  const Eigen::Vector3d q = surface.pose.inverse() * container.pose.translation();
  return container_top <= height + 0.01 && height - container_top <= reach && std::abs(q.x()) <= surface.extents.x() / 2 + 0.05 &&
         std::abs(q.y()) <= surface.extents.y() / 2 + 0.05;
}

// A box's outline along e0, e1 (its corners' extremes).
std::pair<Eigen::Vector2d, Eigen::Vector2d> outline_along(const MapObject& o, const Eigen::Vector3d& e0, const Eigen::Vector3d& e1) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = Eigen::Vector2d::Constant(-1e9);
  for (int corner = 0; corner < 4; ++corner) {
    const Eigen::Vector3d local((corner & 1 ? 0.5 : -0.5) * o.extents.x(), (corner & 2 ? 0.5 : -0.5) * o.extents.y(), 0);
    const Eigen::Vector3d w = o.pose * local;
    const Eigen::Vector2d a(e0.dot(w), e1.dot(w));
    lo = lo.cwiseMin(a), hi = hi.cwiseMax(a);
  }
  return {lo, hi};
}

// A front nobody opened, typed by its shape: taller than wide, a door (a refrigerator's when as tall
// as map.fridge_min_height); wider than tall, a drawer; near square (within 25 %), by its longest
// handle: a horizontal bar is a drawer's, a vertical one a door's. A bottom-hinged door looks like a
// drawer until it is opened.
std::pair<ObjectType, std::string> kind_by_shape(const fronts::Hypothesis& h, const Eigen::Vector2d& size,
                                                 const fixtures::FixtureSet* fixtures, const Eigen::Vector3d& up,
                                                 const Params& params) {
  const double width = size.x(), height = size.y();
  std::optional<bool> horizontal_bar;
  double longest = 0;
  if (fixtures)
    for (const int f : h.fixtures)
      if (f >= 0 && std::size_t(f) < fixtures->handles.size() && fixtures->handles[std::size_t(f)].length() > longest) {
        const auto& bar = fixtures->handles[std::size_t(f)];
        longest = bar.length();
        horizontal_bar = std::abs((bar.b - bar.a).normalized().dot(up)) < 0.5;
      }
  const bool square = std::max(width, height) <= 1.25 * std::min(width, height);
  const bool door = square && horizontal_bar ? !*horizontal_bar : height > width;
  const std::string shape =
      fmt::format("{:.2f} m wide, {:.2f} m tall", width, height) +
      (horizontal_bar ? std::string(*horizontal_bar ? ", a horizontal handle" : ", a vertical handle") : "");
  if (!door) return {ObjectType::Drawer, "a drawer by its shape (" + shape + ")"};
  if (height >= params.fridge_min_height) return {ObjectType::Refrigerator, "a tall door by its shape (" + shape + ")"};
  return {ObjectType::Cupboard, "a door by its shape (" + shape + ")"};
}

}  // namespace

std::vector<Opening> read_openings(const std::filesystem::path& path) {
  const H5File file = H5File::open_read(path);
  check_schema(file, "articulation");
  if (!file.exists("/in_map/map_from_standpoint") || !file.exists("/front/depth"))
    throw InputError(path.string(), "has no joints in the map (semap-interact was run without --in cloud, planes, fixtures, hypotheses)");
  const auto type = file.read<std::int32_t>("/type").data;
  const auto axis = file.read<double>("/axis").data;
  const auto origin = file.read<double>("/origin").data;
  const auto range = file.read<double>("/range").data;
  const auto depth = file.read<double>("/front/depth").data;
  const auto transforms = file.read<double>("/in_map/map_from_standpoint").data;
  const std::string name_list = file.string_attribute("/", "names");
  const auto names = name_list.empty() ? std::vector<std::string>() : split(name_list, ',');  // no episodes: none
  const std::size_t n = type.size();
  if (names.size() != n || depth.size() != n || transforms.size() != 16 * n) throw InputError(path.string(), "its datasets disagree on the number of interactions");
  std::vector<Opening> out;
  for (std::size_t i = 0; i < n; ++i) {
    Opening o;
    o.name = names[i];
    o.type = type[i] == 2 ? JointType::Prismatic : type[i] == 3 ? JointType::Revolute : JointType::None;
    o.axis = {axis[3 * i], axis[3 * i + 1], axis[3 * i + 2]};
    o.origin = {origin[3 * i], origin[3 * i + 1], origin[3 * i + 2]};
    o.range = range[i];
    o.depth = depth[i];
    const std::vector<double> rows(transforms.begin() + long(16 * i), transforms.begin() + long(16 * i + 16));
    if (std::all_of(rows.begin(), rows.end(), [](double v) { return std::isfinite(v); }))
      o.map_from_standpoint = rigid_from_row_major(rows, path.string() + " " + o.name);
    out.push_back(std::move(o));
  }
  return out;
}

std::size_t snap_edges(std::vector<Eigen::Vector2d>& low, std::vector<Eigen::Vector2d>& high, double distance) {
  std::size_t moved = 0;
  const std::size_t n = low.size();
  for (int axis = 0; axis < 2; ++axis) {
    // Edges: (rectangle, high?) with their value; edges of neighbouring rectangles within the
    // distance are one edge (union-find), placed at their mean.
    struct Edge {
      std::size_t rect;
      bool is_high;
      double value;
    };
    std::vector<Edge> edges;
    for (std::size_t i = 0; i < n; ++i) edges.push_back({i, false, low[i][axis]}), edges.push_back({i, true, high[i][axis]});
    UnionFind sets(edges.size());
    for (std::size_t a = 0; a < edges.size(); ++a)
      for (std::size_t b = a + 1; b < edges.size(); ++b) {
        const Edge &e = edges[a], &f = edges[b];
        if (e.rect == f.rect || std::abs(e.value - f.value) > distance) continue;
        if (!grown_overlap(low[e.rect], high[e.rect], low[f.rect], high[f.rect], distance)) continue;
        sets.join(b, a);
      }
    std::map<std::size_t, std::pair<double, int>> mean;
    for (std::size_t a = 0; a < edges.size(); ++a) {
      auto& m = mean[sets.find(a)];
      m.first += edges[a].value, m.second += 1;
    }
    for (std::size_t a = 0; a < edges.size(); ++a) {
      const auto& m = mean[sets.find(a)];
      if (m.second < 2) continue;
      const double value = m.first / m.second;
      double& target = edges[a].is_high ? high[edges[a].rect][axis] : low[edges[a].rect][axis];
      if (target != value) ++moved;
      target = value;
    }
  }
  return moved;
}

SemanticMap assemble_map(const Inputs& in, const Params& params) {
  Builder b;
  b.map.timepoint = params.timepoint;
  const Eigen::Vector3d up = in.planes ? in.planes->up() : Eigen::Vector3d::UnitZ();
  if (!in.planes) b.map.missing.push_back("no planes: walls, floor, ceiling and horizontal surfaces are not in the map");
  if (!in.hypotheses) b.map.missing.push_back("no front hypotheses: no doors or drawers are in the map");
  if (!in.openings) b.map.missing.push_back("no articulation: no front was opened, so no container and no joint is in the map");

  // Planes: structure and horizontal surfaces, boxes behind their faces.
  std::vector<int> counter_tops;
  if (in.planes) {
    const auto [e0, e1] = in.planes->room_directions();
    for (const auto& p : in.planes->planes) {
      ObjectType type;
      switch (p.label) {
        case planes::Label::Floor: type = ObjectType::Floor; break;
        case planes::Label::Ceiling: type = ObjectType::Ceiling; break;
        case planes::Label::Wall: type = ObjectType::Wall; break;
        case planes::Label::CounterTop: type = ObjectType::CounterTop; break;
        case planes::Label::Table: type = ObjectType::Table; break;
        case planes::Label::Shelf: type = ObjectType::Shelf; break;
        default: continue;  // fronts come from the hypotheses, undersides are no objects
      }
      if (p.hull.size() < 3) continue;
      const PlaneFrame frame = p.frame(up);
      Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = Eigen::Vector2d::Constant(-1e9);
      for (const auto& q : p.hull) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
      const Eigen::Vector3d face = frame.from_plane((lo + hi) / 2), normal = frame.normal;
      Eigen::Isometry3d pose;
      Eigen::Vector3d extents;
      if (p.horizontal()) {
        // Its outline along the room's two horizontal main directions (the plane's own (u, v)
        // need not follow them); depth along the shorter side, width along the longer; z up
        // whichever way the face looks.
        Eigen::Vector2d alo = Eigen::Vector2d::Constant(1e9), ahi = Eigen::Vector2d::Constant(-1e9);
        for (const auto& q : p.hull) {
          const Eigen::Vector3d w = frame.from_plane(q);
          const Eigen::Vector2d a(e0.dot(w), e1.dot(w));
          alo = alo.cwiseMin(a), ahi = ahi.cwiseMax(a);
        }
        std::tie(pose, extents) = horizontal_box(alo, ahi, up.dot(face), normal.dot(up) >= 0, e0, e1, up, params.surface_thickness);
      } else {
        pose = box_pose(face - normal * params.surface_thickness / 2, normal, up);
        extents = {params.surface_thickness, hi.x() - lo.x(), hi.y() - lo.y()};
      }
      const int id = b.add(type, pose, extents, -1, "plane labelled " + planes::to_string(p.label) + " (" + std::to_string(p.inliers.size()) + " points)");
      if (type == ObjectType::CounterTop) counter_tops.push_back(id);
    }
  }

  // Fronts: the hypotheses' rectangles, snapped per plane.
  const auto& hyps = in.hypotheses ? *in.hypotheses : std::vector<fronts::Hypothesis>();
  // The file keeps the rectangles' corners in the map: back into each plane's (u, v).
  std::vector<Eigen::Vector2d> low, high;
  for (const auto& h : hyps) {
    Eigen::Vector2d lo = h.low, hi = h.high;
    if (in.planes && h.plane >= 0 && h.plane < int(in.planes->planes.size())) {
      const PlaneFrame frame = in.planes->planes[std::size_t(h.plane)].frame(up);
      lo = Eigen::Vector2d::Constant(1e9), hi = Eigen::Vector2d::Constant(-1e9);
      for (const auto& c : h.corners) lo = lo.cwiseMin(frame.to_plane(c)), hi = hi.cwiseMax(frame.to_plane(c));
    }
    low.push_back(lo), high.push_back(hi);
  }
  if (in.planes) {
    std::map<int, std::vector<std::size_t>> by_plane;
    for (std::size_t k = 0; k < hyps.size(); ++k) by_plane[hyps[k].plane].push_back(k);
    for (const auto& [plane, members] : by_plane) {
      std::vector<Eigen::Vector2d> lo, hi;
      for (auto k : members) lo.push_back(low[k]), hi.push_back(high[k]);
      snap_edges(lo, hi, params.snap_distance);
      for (std::size_t m = 0; m < members.size(); ++m) low[members[m]] = lo[m], high[members[m]] = hi[m];
    }
  }
  std::vector<int> front_object(hyps.size(), -1), container_of(hyps.size(), -1);
  std::map<std::size_t, int> knob_owner;  // knobs an oven claimed: they are its parts
  for (std::size_t k = 0; k < hyps.size(); ++k) {
    const auto& h = hyps[k];
    if (!in.planes || h.plane < 0 || h.plane >= int(in.planes->planes.size())) {
      b.map.missing.push_back("front hypothesis " + std::to_string(k) + ": its plane is not in the planes given; left out");
      continue;
    }
    const PlaneFrame frame = in.planes->planes[std::size_t(h.plane)].frame(up);
    const Eigen::Vector2d size = high[k] - low[k];
    const Eigen::Vector3d face = frame.from_plane((low[k] + high[k]) / 2);
    const Eigen::Isometry3d front_pose = box_pose(face - frame.normal * params.front_thickness / 2, frame.normal, up);
    const Eigen::Vector3d front_extents(params.front_thickness, size.x(), size.y());
    // Its opening: semap-interact names the hypothesis it measured "opened (interaction_NNN)".
    const Opening* opening = nullptr;
    if (in.openings && h.why.rfind("opened (", 0) == 0)
      for (const auto& o : *in.openings)
        if (h.why == "opened (" + o.name + ")") opening = &o;
    if (!opening) {
      // Not opened: the container from the front's shape, no joint (none was learned), no depth.
      const auto [kind, evidence] = kind_by_shape(h, size, in.fixtures, up, params);
      const std::string source =
          h.ambiguous ? "front hypothesis, ambiguous (" + h.why + ")" : "front hypothesis from colour";
      const int container = b.add(kind, box_pose(face - frame.normal * params.min_depth / 2, frame.normal, up),
                                  {params.min_depth, size.x(), size.y()}, -1, source + "; not opened: " + evidence);
      const int front = b.add(ObjectType::Door, front_pose, front_extents, container,
                              "the front of " + b.map.objects[std::size_t(container)].name + "; not opened");
      b.map.objects[std::size_t(container)].joint.type = JointType::None;
      b.map.objects[std::size_t(front)].joint.type = JointType::None;
      b.map.missing.push_back(b.map.objects[std::size_t(front)].name +
                              ": not opened, so its joint and depth are unknown (" +
                              b.map.objects[std::size_t(container)].name + " by its shape)");
      front_object[k] = front;
      container_of[k] = container;
      continue;
    }
    if (opening->type == JointType::None || !opening->map_from_standpoint) {
      front_object[k] = b.add(ObjectType::Door, front_pose, front_extents, -1, "opened (" + opening->name + ") but no joint in the map");
      b.map.missing.push_back(b.map.objects[std::size_t(front_object[k])].name + ": " + opening->name + " gave no joint in the map");
      continue;
    }
    const Eigen::Isometry3d& m = *opening->map_from_standpoint;
    Joint joint;
    joint.type = opening->type;
    joint.axis = (m.linear() * opening->axis).normalized();
    joint.lower = 0;
    joint.upper = opening->range;
    joint.source = opening->name;
    joint.origin = opening->type == JointType::Prismatic ? face : Eigen::Vector3d(m * opening->origin);
    // The container's kind, by the evidence.
    ObjectType kind = ObjectType::Drawer;
    std::vector<std::size_t> claimed;
    std::string evidence = "slides out along its handle's pull (" + opening->name + ")";
    if (opening->type == JointType::Revolute) {
      if (std::abs(joint.axis.dot(up)) < 0.5) {
        std::vector<std::size_t> knobs;
        if (in.fixtures)
          for (std::size_t j = 0; j < in.fixtures->knobs.size(); ++j) {
            const auto& knob = in.fixtures->knobs[j];
            if (knob.front != h.plane) continue;
            const Eigen::Vector2d q = frame.to_plane(knob.centre);
            if (q.x() >= low[k].x() && q.x() <= high[k].x() && q.y() >= low[k].y() && q.y() <= high[k].y() + params.knob_reach) knobs.push_back(j);
          }
        claimed = knobs;
        kind = knobs.empty() ? ObjectType::Dishwasher : ObjectType::Oven;
        evidence = "hinged at the bottom (" + opening->name + "), " +
                   (knobs.empty() ? std::string("no control knobs") : std::to_string(knobs.size()) + " control knobs on or above it");
      } else if (size.y() >= params.fridge_min_height) {
        kind = ObjectType::Refrigerator;
        evidence = "a side-hinged door " + std::to_string(size.y()).substr(0, 4) + " m tall (" + opening->name + ")";
      } else {
        kind = ObjectType::Cupboard;
        evidence = "a side-hinged door (" + opening->name + ")";
      }
    }
    const double depth = std::isfinite(opening->depth) && opening->depth >= params.min_depth ? opening->depth : 0.0;
    if (depth == 0.0) b.map.missing.push_back(opening->name + ": the container's depth was not measured");
    const Eigen::Isometry3d container_pose = box_pose(face - frame.normal * (depth / 2), frame.normal, up);
    const int container = b.add(kind, container_pose, {depth, size.x(), size.y()}, -1, evidence);
    const int front = b.add(ObjectType::Door, front_pose, front_extents, container, "the front of " + b.map.objects[std::size_t(container)].name);
    if (kind == ObjectType::Drawer) {
      b.map.objects[std::size_t(container)].joint = joint;  // the drawer slides, its front with it
      b.map.objects[std::size_t(front)].joint.type = JointType::Fixed;
    } else {
      b.map.objects[std::size_t(container)].joint.type = JointType::Fixed;
      b.map.objects[std::size_t(front)].joint = joint;  // the door turns on the cupboard
    }
    front_object[k] = front;
    container_of[k] = container;
    for (auto j : claimed) knob_owner[j] = container;
  }

  // Handles and knobs: parts of the front whose hypothesis holds them.
  if (in.fixtures) {
    const std::size_t handles = in.fixtures->handles.size();
    auto owner = [&](int fixture) {
      int best = -1;
      for (std::size_t k = 0; k < hyps.size(); ++k)
        if (front_object[k] >= 0 && std::find(hyps[k].fixtures.begin(), hyps[k].fixtures.end(), fixture) != hyps[k].fixtures.end())
          if (best < 0 || (container_of[k] >= 0 && container_of[std::size_t(best)] < 0)) best = int(k);  // an opened front first
      return best;
    };
    auto plane_normal = [&](int plane) {
      return in.planes && plane >= 0 && plane < int(in.planes->planes.size()) ? Eigen::Vector3d(in.planes->planes[std::size_t(plane)].coefficients.head<3>())
                                                                                : Eigen::Vector3d::UnitX();
    };
    for (std::size_t j = 0; j < handles; ++j) {
      const auto& bar = in.fixtures->handles[j];
      const int k = owner(int(j));
      const Eigen::Isometry3d pose = box_pose(bar.centre(), plane_normal(bar.front), up);
      const Eigen::Vector3d along = pose.linear().transpose() * (bar.b - bar.a);
      const double thick = std::max(2 * bar.radius, 0.01);
      const int parent = k >= 0 ? front_object[std::size_t(k)] : -1;
      const int id = b.add(ObjectType::Handle, pose, {thick, std::abs(along.y()) + thick, std::abs(along.z()) + thick}, parent,
                           "bar " + std::to_string(bar.length()).substr(0, 4) + " m long");
      b.map.objects[std::size_t(id)].joint.type = parent >= 0 ? JointType::Fixed : JointType::None;
      if (parent < 0) b.map.missing.push_back(b.map.objects[std::size_t(id)].name + ": on no front hypothesis");
    }
    for (std::size_t j = 0; j < in.fixtures->knobs.size(); ++j) {
      const auto& knob = in.fixtures->knobs[j];
      const int k = owner(int(handles + j));
      const double d = std::max(2 * knob.radius, 0.01);
      const auto claimed = knob_owner.find(j);
      const int parent = claimed != knob_owner.end() ? claimed->second : k >= 0 ? front_object[std::size_t(k)] : -1;
      const int id = b.add(ObjectType::ControlKnob, box_pose(knob.centre, plane_normal(knob.front), up), {d, d, d}, parent, "knob");
      b.map.objects[std::size_t(id)].joint.type = parent >= 0 ? JointType::Fixed : JointType::None;
    }
  }

  // Horizontal surfaces found across the scans (semap-surfaces): one the planes gave already (at
  // its height, overlapping its outline) is confirmed by it; any other joins the map, a counter
  // top where a container stands under it, a table at table height and at least table depth
  // (a shelf board of an open shelf is as high, and shallower), else a shelf.
  if (in.surfaces) {
    const auto& file = *in.surfaces;
    const auto [e0, e1] = in.planes ? in.planes->room_directions() : std::pair<Eigen::Vector3d, Eigen::Vector3d>(file.frame.e0, file.frame.e1);
    double floor = 0;  // the map frame's floor unless the planes found one
    for (const auto& o : b.map.objects)
      if (o.type == ObjectType::Floor) floor = up.dot(o.pose.translation()) + o.extents.z() / 2;
    const std::size_t before = b.map.objects.size();
    for (std::size_t k = 0; k < file.surfaces.size(); ++k) {
      const auto& s = file.surfaces[k];
      if (s.hull.size() < 3) continue;
      Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = Eigen::Vector2d::Constant(-1e9);
      const double height = up.dot(file.corner(s, s.hull.front()));  // every corner is at the surface's height
      for (const auto& q : s.hull) {
        const Eigen::Vector3d w = file.corner(s, q);
        lo = lo.cwiseMin(Eigen::Vector2d(e0.dot(w), e1.dot(w))), hi = hi.cwiseMax(Eigen::Vector2d(e0.dot(w), e1.dot(w)));
      }
      const std::string seen = "surface " + std::to_string(k) + " of the scans (" + std::to_string(s.scans.size()) + " scans)";
      int same = -1;
      for (std::size_t i = 0; i < before && same < 0; ++i) {
        const auto& o = b.map.objects[i];
        if (!is_horizontal_surface(o.type) || std::abs(up.dot(o.pose.translation()) + o.extents.z() / 2 - height) > params.surface_match_height) continue;
        const auto [olo, ohi] = outline_along(o, e0, e1);
        if (grown_overlap(lo, hi, olo, ohi, 0.0)) same = int(i);
      }
      if (same >= 0) {
        b.map.objects[std::size_t(same)].evidence += "; " + seen;
        continue;
      }
      MapObject box;
      std::tie(box.pose, box.extents) = horizontal_box(lo, hi, height, true, e0, e1, up, params.surface_thickness);
      int containers_under = 0;
      for (std::size_t i = 0; i < before; ++i) containers_under += stands_under(b.map.objects[i], box, up, params.kitchenette_reach);
      const double above_floor = height - floor;
      const bool table_like = above_floor >= params.table_min_height && above_floor <= params.table_max_height && (hi - lo).minCoeff() >= params.table_min_depth;
      const ObjectType type = containers_under > 0 ? ObjectType::CounterTop : table_like ? ObjectType::Table : ObjectType::Shelf;
      const int id = b.add(type, box.pose, box.extents, -1,
                           seen + (containers_under > 0 ? ", containers under it" : type == ObjectType::Table ? ", at table height" : "") + "; no plane of the map");
      if (type == ObjectType::CounterTop) counter_tops.push_back(id);
    }
  }

  // Kitchenettes: a counter top and the containers under it.
  for (int top : counter_tops) {
    const MapObject surface = b.map.objects[std::size_t(top)];
    const double height = up.dot(surface.pose.translation()) + surface.extents.z() / 2;
    std::vector<int> under;
    for (std::size_t i = 0; i < b.map.objects.size(); ++i)
      if (stands_under(b.map.objects[i], surface, up, params.kitchenette_reach)) under.push_back(int(i));
    if (under.empty()) continue;
    // Its box: the counter top's outline down to the floor under the lowest container.
    double bottom = height - surface.extents.z();
    for (int i : under) bottom = std::min(bottom, up.dot(b.map.objects[std::size_t(i)].pose.translation()) - b.map.objects[std::size_t(i)].extents.z() / 2);
    Eigen::Isometry3d pose = surface.pose;
    pose.translation() += up * ((bottom + height) / 2 - up.dot(surface.pose.translation()));
    const int piece = b.add(ObjectType::Kitchenette, pose, {surface.extents.x(), surface.extents.y(), height - bottom}, -1,
                            std::to_string(under.size()) + " containers under " + surface.name);
    b.map.objects[std::size_t(top)].parent = piece;
    b.map.objects[std::size_t(top)].joint.type = JointType::Fixed;
    for (int i : under) b.map.objects[std::size_t(i)].parent = piece;
  }
  return std::move(b.map);
}

}  // namespace semap::semantic_map
