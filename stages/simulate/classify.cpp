// Object types of a URDF scene from its structure and shapes (see urdf_scene.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "box_grid.hpp"
#include "episodes.hpp"
#include "semap/common/pointcloud.hpp"
#include "urdf_scene.hpp"

namespace semap::simulate {
namespace {

// World-aligned box of a link's own visuals.
Eigen::AlignedBox3d own_box(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses, int link) {
  Eigen::AlignedBox3d box;
  for (const auto& v : scene.links[link].visuals) {
    box.extend(transformed_box(visual_bounds(v), poses[link]));
  }
  return box;
}

// For every link, the moving front it hangs from through fixed joints only (not itself), or -1;
// each chain is walked once, so a deep one costs its length, not its length squared.
std::vector<int> fronts_above(const Scene& scene) {
  constexpr int kUnknown = -2;
  std::vector<int> above(scene.links.size(), kUnknown);
  std::vector<int> path;
  for (std::size_t start = 0; start < scene.links.size(); ++start) {
    int l = int(start), answer = -1;
    while (above[l] == kUnknown) {
      const int j = scene.links[l].parent_joint;
      if (j < 0 || scene.joints[j].type != JointType::Fixed) break;  // answer -1 for l
      path.push_back(l);
      const int parent = scene.joints[j].parent;
      const ObjectType t = scene.links[parent].type;
      if (t == ObjectType::Drawer || t == ObjectType::Door) {
        answer = parent;
        path.pop_back();
        above[l] = parent;
        break;
      }
      l = parent;
    }
    if (above[l] != kUnknown) answer = above[l];
    else above[l] = answer;
    for (int k : path) above[k] = answer;
    path.clear();
  }
  return above;
}

// The box of a link's own visuals in its own frame.
Eigen::AlignedBox3d local_box(const Link& link) {
  Eigen::AlignedBox3d box;
  for (const auto& v : link.visuals) box.extend(visual_bounds(v));
  return box;
}

Eigen::Vector3d sorted_sizes(const Eigen::AlignedBox3d& box) {
  Eigen::Vector3d d = box.sizes();
  std::sort(d.data(), d.data() + 3);
  return d;
}

bool is_knob_cylinder(const Link& link) {
  if (link.visuals.size() != 1 || link.visuals[0].shape != Shape::Cylinder) return false;
  return link.visuals[0].size.x() <= 0.04 && link.visuals[0].size.y() <= 0.08;
}

// A door's shape: a panel at least 25 cm each way across its face, at most a third as thick as
// it is wide (a fridge door with its shelves is; a tap's spout is not).
bool is_panel(const Eigen::AlignedBox3d& box) {
  const Eigen::Vector3d d = sorted_sizes(box);
  return d[1] >= 0.25 && d[0] <= d[1] / 3;
}

// Fits in 8 cm every way: a knob; no door or drawer is that small.
bool is_knob_sized(const Eigen::AlignedBox3d& box) { return !box.isEmpty() && box.sizes().maxCoeff() <= 0.08; }

// The link that carries a moving joint's geometry: its child, or when the child is an empty frame
// (a model's "..._link" between joint and mesh) the largest of the parts fixed to it; -1 if none.
int moving_body(const Scene& scene, const std::vector<std::vector<int>>& fixed_children, int child) {
  if (!scene.links[child].visuals.empty()) return child;
  int best = -1;
  double best_volume = -1;
  for (int c : fixed_children[child]) {
    const auto box = local_box(scene.links[c]);
    if (box.isEmpty()) continue;
    if (box.volume() > best_volume) best_volume = box.volume(), best = c;
  }
  return best;
}

// The joint's axis in the world, and whether the line it turns about runs along an edge of the
// body (a door's hinge) rather than through it (a tap, a lever, a turntable).
struct Axis {
  Eigen::Vector3d direction;
  bool at_edge = false;
  bool at_bottom = false;  // horizontal, along the body's lower edge (an oven's or dishwasher's door)
  bool at_top = false;     // horizontal, along its upper edge (a wall cupboard's flap)
};

Axis axis_of(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses, const Joint& joint, int body) {
  const Eigen::Isometry3d world_from_joint = poses[joint.parent] * joint.parent_from_joint;
  Axis axis;
  axis.direction = (world_from_joint.linear() * joint.axis).normalized();
  const auto box = local_box(scene.links[body]);
  if (box.isEmpty()) return axis;
  // In the body's frame at its closed pose (the scene's joint values may have it open); the body
  // is the joint's child or a part fixed to it (moving_body).
  Eigen::Isometry3d world_from_body = world_from_joint;
  if (body != joint.child)
    world_from_body = world_from_body * scene.joints[scene.links[body].parent_joint].parent_from_joint;
  const Eigen::Isometry3d body_from_world = world_from_body.inverse();
  const Eigen::Vector3d p = body_from_world * world_from_joint.translation(),
                        d = (body_from_world.linear() * axis.direction).normalized();
  const Eigen::Vector3d to_centre = box.center() - p;
  const Eigen::Vector3d across = to_centre - to_centre.dot(d) * d;
  if (across.norm() < 1e-6) return axis;
  const Eigen::Vector3d u = across.normalized();
  const double half = 0.5 * (u.cwiseAbs().array() * box.sizes().array()).sum();
  axis.at_edge = across.norm() >= half - 0.05;  // the hinge line within 5 cm of the body's side
  if (axis.at_edge && std::abs(axis.direction.z()) < 0.34) {
    const Eigen::Vector3d centre_world = world_from_body * box.center(), hinge_world = world_from_joint.translation();
    axis.at_bottom = hinge_world.z() < centre_world.z() - 0.05;
    axis.at_top = hinge_world.z() > centre_world.z() + 0.05;
  }
  return axis;
}

// A link's own box in another link's frame.
Eigen::AlignedBox3d box_in_frame(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses, int frame, int link) {
  return transformed_box(local_box(scene.links[link]), poses[frame].inverse() * poses[link]);
}

// A front's body in its own frame: its panel and the parts fixed to it that are more than 8 cm
// across in two directions (sides, bottom; not its handles). Once per front: a front with many
// parts fixed to it costs their number, not its square.
Eigen::AlignedBox3d front_body(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses,
                               const std::vector<std::vector<int>>& fixed_children, int front) {
  Eigen::AlignedBox3d body = local_box(scene.links[front]);
  std::vector<int> stack = fixed_children[front];
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    const auto box = box_in_frame(scene, poses, front, l);
    if (!box.isEmpty() && sorted_sizes(box)[1] > 0.08) body.extend(box);
    stack.insert(stack.end(), fixed_children[l].begin(), fixed_children[l].end());
  }
  return body;
}

// Whether a part fixed to a front reaches 5 mm or more out of the front's body (front_body, its
// frame): a handle stands proud, a divider does not.
bool stands_proud(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses, const Eigen::AlignedBox3d& body,
                  int front, int part) {
  const auto own = box_in_frame(scene, poses, front, part);
  if (body.isEmpty() || own.isEmpty()) return false;
  if (((own.max() - body.max()).array() >= 0.005).any() || ((body.min() - own.min()).array() >= 0.005).any())
    return true;
  // Flush with the front's outer face (a rack's grip on its front rail) also counts, unless it
  // spans the front end to end along its length, as a divider or a rail does.
  const bool at_face =
      ((body.max() - own.max()).array() <= 0.002).any() || ((own.min() - body.min()).array() <= 0.002).any();
  int longest = 0;
  own.sizes().maxCoeff(&longest);
  return at_face && own.sizes()[longest] < 0.9 * body.sizes()[longest];
}

// The nearest ancestor with geometry of a joint's parent, through frames without any, and whether
// every joint on the way is fixed (a knob turns on a panel or a front, not on another lever).
std::pair<int, bool> mount_of(const Scene& scene, int link) {
  while (link >= 0 && scene.links[link].visuals.empty()) {
    const int j = scene.links[link].parent_joint;
    if (j < 0) return {-1, true};
    if (scene.joints[j].type != JointType::Fixed) return {link, false};
    link = scene.joints[j].parent;
  }
  return {link, true};
}

// Whether a block is flat on top: of a 7 x 7 grid over its footprint, at least 70 % of the points
// meet the block's own geometry within 2 cm of its top (a basin or a sofa's backrest does not).
bool solid_top(const Link& link, const Eigen::Isometry3d& world_from_link, const Eigen::AlignedBox3d& box) {
  const int n = 7;
  std::vector<double> highest(n * n, -1e300);
  const Eigen::Vector2d lo = box.min().head<2>(), size = box.sizes().head<2>();
  auto cell_point = [&](int i, int j) {
    return Eigen::Vector2d(lo + size.cwiseProduct(Eigen::Vector2d((i + 0.5) / n, (j + 0.5) / n)));
  };
  for (const auto& v : link.visuals) {
    const Eigen::Isometry3d t = world_from_link * v.link_from_visual;
    if (v.shape != Shape::Mesh) {
      // A box, cylinder or sphere covers its world box from above (the table's top; a shelf
      // frame's two sides cover a strip of their footprint).
      const Eigen::AlignedBox3d world = transformed_box(visual_bounds(v), world_from_link);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const Eigen::Vector2d p = cell_point(i, j);
          if ((p.array() >= world.min().head<2>().array()).all() && (p.array() <= world.max().head<2>().array()).all())
            highest[std::size_t(i * n + j)] = std::max(highest[std::size_t(i * n + j)], world.max().z());
        }
      continue;
    }
    for (const auto& tri : v.triangles) {
      const Eigen::Vector3d a = t * v.vertices[tri[0]].cast<double>(), b = t * v.vertices[tri[1]].cast<double>(),
                            c = t * v.vertices[tri[2]].cast<double>();
      const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
      if (std::abs(det) < 1e-12) continue;  // seen edge on from above
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const Eigen::Vector2d p = cell_point(i, j);
          const double u = ((p.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (p.y() - a.y())) / det;
          const double w = ((b.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (b.y() - a.y())) / det;
          if (u < 0 || w < 0 || u + w > 1) continue;
          highest[std::size_t(i * n + j)] =
              std::max(highest[std::size_t(i * n + j)], a.z() + u * (b.z() - a.z()) + w * (c.z() - a.z()));
        }
    }
  }
  int flat = 0;
  for (const double z : highest) flat += z >= box.max().z() - 0.02;
  return flat >= 0.7 * n * n;
}

// Whether a part of boxes, cylinders and spheres is open under its top (a table on its legs): at
// half its height, less than 30 % of a 7 x 7 grid over its footprint is inside its geometry.
// Meshes are taken as solid.
bool on_legs(const Link& link, const Eigen::Isometry3d& world_from_link, const Eigen::AlignedBox3d& box) {
  const int n = 7;
  const double mid = box.center().z();
  int inside = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d p =
          box.min().head<2>() + box.sizes().head<2>().cwiseProduct(Eigen::Vector2d((i + 0.5) / n, (j + 0.5) / n));
      for (const auto& v : link.visuals) {
        if (v.shape == Shape::Mesh) return false;
        const Eigen::AlignedBox3d world = transformed_box(visual_bounds(v), world_from_link);
        if (world.contains(Eigen::Vector3d(p.x(), p.y(), mid))) {
          ++inside;
          break;
        }
      }
    }
  return inside < 0.3 * n * n;
}

// A horizontal board is a counter top when fronts (a storage construct) stand below it, a table
// when it is at table height with open space around, and a shelf when side boards rise beside
// it or it is too small or too high for a table.
// Whether a drawer or door stands under the part: its centre within the part's footprint (5 cm
// slack), its top no higher than the part's top.
bool fronts_below(const Scene& scene, const std::vector<Eigen::AlignedBox3d>& boxes, const BoxGrid& grid,
                  std::size_t part) {
  const auto& box = boxes[part];
  const Eigen::Vector2d lo = box.min().head<2>(), hi = box.max().head<2>();
  for (std::size_t o : grid.near(lo, hi, 0.05)) {
    const ObjectType t = scene.links[o].type;
    if ((t != ObjectType::Drawer && t != ObjectType::Door) || boxes[o].isEmpty()) continue;
    const Eigen::Vector2d c = boxes[o].center().head<2>();
    const bool under = (c.array() >= lo.array() - 0.05).all() && (c.array() <= hi.array() + 0.05).all();
    if (under && boxes[o].max().z() <= box.max().z() + 0.02) return true;
  }
  return false;
}

// Whether a front closes over the part's height beside it: a board inside a cupboard is a shelf.
bool behind_a_front(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses,
                    const std::vector<Eigen::AlignedBox3d>& boxes, const BoxGrid& grid, std::size_t part) {
  const auto& box = boxes[part];
  const Eigen::Vector2d lo = box.min().head<2>(), hi = box.max().head<2>();
  for (std::size_t o : grid.near(lo, hi, 0.1)) {
    const ObjectType t = scene.links[o].type;
    if ((t != ObjectType::Drawer && t != ObjectType::Door) || boxes[o].isEmpty()) continue;
    const auto& f = boxes[o];
    // In front of it: across its face (the front's wider horizontal side; a drawer's is across its
    // pull) over half the part's length, and within 10 cm of it (a tall unit's door beside a counter is not).
    bool face_along_x = f.sizes().x() >= f.sizes().y();
    if (t == ObjectType::Drawer && scene.links[o].parent_joint >= 0) {
      const Joint& j = scene.joints[std::size_t(scene.links[o].parent_joint)];
      const Eigen::Vector3d pull = poses[std::size_t(j.parent)].linear() * j.parent_from_joint.linear() * j.axis;
      face_along_x = std::abs(pull.x()) < std::abs(pull.y());
    }
    const double gap_x = std::max({0.0, f.min().x() - hi.x(), lo.x() - f.max().x()});
    const double gap_y = std::max({0.0, f.min().y() - hi.y(), lo.y() - f.max().y()});
    const double along_x = std::min(hi.x(), f.max().x()) - std::max(lo.x(), f.min().x());
    const double along_y = std::min(hi.y(), f.max().y()) - std::max(lo.y(), f.min().y());
    const bool in_front = face_along_x ? along_x >= 0.5 * (hi.x() - lo.x()) && gap_y <= 0.1
                                       : along_y >= 0.5 * (hi.y() - lo.y()) && gap_x <= 0.1;
    if (in_front && f.min().z() < box.max().z() - 0.02 && f.max().z() > box.max().z() + 0.02) return true;
  }
  return false;
}

// Whether side boards rise beside a part (within 5 cm, 30 cm or taller, reaching 10 cm over its
// top and below its bottom): a board between them is a shelf, not a table.
bool enclosed_by_sides(const std::vector<Eigen::AlignedBox3d>& boxes, const BoxGrid& grid, std::size_t part) {
  const auto& box = boxes[part];
  const Eigen::Vector2d lo = box.min().head<2>(), hi = box.max().head<2>();
  for (std::size_t o : grid.near(lo, hi, 0.05)) {
    if (o == part || boxes[o].isEmpty()) continue;
    const auto& b = boxes[o];
    const double gap_x = std::max({0.0, b.min().x() - hi.x(), lo.x() - b.max().x()});
    const double gap_y = std::max({0.0, b.min().y() - hi.y(), lo.y() - b.max().y()});
    if (gap_x <= 0.05 && gap_y <= 0.05 && b.sizes().z() >= 0.3 && b.max().z() > box.max().z() + 0.1 &&
        b.min().z() < box.min().z())
      return true;
  }
  return false;
}

ObjectType board_type(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses,
                      const std::vector<Eigen::AlignedBox3d>& boxes, const BoxGrid& grid, std::size_t board) {
  const auto& box = boxes[board];
  if (fronts_below(scene, boxes, grid, board) && !behind_a_front(scene, poses, boxes, grid, board))
    return ObjectType::CounterTop;
  const bool enclosed = enclosed_by_sides(boxes, grid, board);
  const Eigen::Vector3d size = box.sizes();
  if (!enclosed && box.max().z() >= 0.6 && box.max().z() <= 1.1 && size.x() * size.y() >= 0.25) return ObjectType::Table;
  return size.x() * size.y() >= 0.03 ? ObjectType::Shelf : ObjectType::None;
}

}  // namespace

void classify(Scene& scene) {
  for (auto& link : scene.links) link.type = ObjectType::None, link.type_reason.clear();
  // Boxes are taken in the model's own axes: a turned model's walls are thin boards there.
  const Eigen::Isometry3d model_from_world = world_from_model(scene).inverse();
  auto poses = scene.world_from_link();
  for (auto& pose : poses) pose = model_from_world * pose;
  std::vector<std::vector<int>> fixed_children(scene.links.size());
  for (const auto& j : scene.joints)
    if (j.type == JointType::Fixed) fixed_children[j.parent].push_back(j.child);
  auto set = [&](int link, ObjectType type, std::string reason) {
    scene.links[link].type = type;
    scene.links[link].type_reason = std::move(reason);
  };
  // 1. What a moving joint carries: sliding out horizontally, a drawer; turning about an edge
  // (vertical or horizontal), a door; small and turning on a panel or front, a knob. Anything
  // else moving is unknown: the structure does not say what it is.
  std::vector<std::pair<int, int>> knob_candidates;  // (body, joint)
  for (std::size_t k = 0; k < scene.joints.size(); ++k) {
    const Joint& j = scene.joints[k];
    if (j.type == JointType::Fixed) continue;
    const int body = moving_body(scene, fixed_children, j.child);
    if (body < 0) {
      scene.links[j.child].type_reason = "moves on " + j.name + " but has no geometry of its own";
      continue;
    }
    const Axis axis = axis_of(scene, poses, j, body);
    const bool vertical = std::abs(axis.direction.z()) > 0.94, horizontal = std::abs(axis.direction.z()) < 0.34;
    if (j.type == JointType::Prismatic) {
      if (horizontal)
        set(body, ObjectType::Drawer, "slides out horizontally on " + j.name);
      else
        set(body, ObjectType::Unknown, "slides on " + j.name + ", not horizontally: a lift, not a drawer");
    } else if (is_knob_sized(local_box(scene.links[body]))) {
      knob_candidates.emplace_back(body, int(k));
    } else if (axis.at_edge && (vertical || horizontal) && is_panel(local_box(scene.links[body]))) {
      set(body, ObjectType::Door,
          std::string("turns on ") + j.name + " about its " +
              (vertical         ? "side edge"
               : axis.at_bottom ? "bottom edge"
               : axis.at_top    ? "top edge"
                                : "edge"));
    } else {
      const std::string why = !axis.at_edge ? " about an axis through itself (a tap, a lever)"
                              : !(vertical || horizontal)
                                  ? " about a slanted edge"
                                  : " about an edge, but is no panel 25 cm or more each way (a tap, a lever)";
      set(body, ObjectType::Unknown, "turns on " + j.name + why);
    }
  }
  for (const auto& [body, k] : knob_candidates) {
    const auto [mount, fixed] = mount_of(scene, scene.joints[k].parent);
    const ObjectType on = mount >= 0 ? scene.links[mount].type : ObjectType::None;
    if (fixed || on == ObjectType::Drawer || on == ObjectType::Door)
      set(body, ObjectType::Knob, "fits in 8 cm and turns on " + scene.joints[k].name + " on a panel or front");
    else
      set(body, ObjectType::Unknown,
          "fits in 8 cm and turns on " + scene.joints[k].name + ", on a part that moves itself");
  }
  // 2. Parts fixed to a front: a small cylinder is a knob; a part small across (8 cm or less in
  // two directions, at most 1.5 m long) that stands proud of the front is a handle, whatever its
  // geometry (bars, meshes); anything else belongs to the front (its sides, its bottom).
  std::vector<bool> on_front(scene.links.size(), false);
  const std::vector<int> above = fronts_above(scene);
  std::unordered_map<int, Eigen::AlignedBox3d> bodies;
  auto body_of = [&](int front) -> const Eigen::AlignedBox3d& {
    auto it = bodies.find(front);
    if (it == bodies.end()) it = bodies.emplace(front, front_body(scene, poses, fixed_children, front)).first;
    return it->second;
  };
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    if (scene.links[l].type != ObjectType::None || above[l] < 0) continue;
    on_front[l] = true;
    const auto box = local_box(scene.links[l]);
    if (box.isEmpty()) continue;
    const Eigen::Vector3d d = sorted_sizes(box);
    if (is_knob_cylinder(scene.links[l])) {
      set(int(l), ObjectType::Knob, "a small cylinder fixed to " + scene.links[above[l]].name);
    } else if (d[1] <= 0.08 && d[2] <= 1.5 && d[2] >= 0.03 &&
               stands_proud(scene, poses, body_of(above[l]), above[l], int(l))) {
      set(int(l), ObjectType::Handle, "small across and standing proud of " + scene.links[above[l]].name);
    }
  }
  // 3. Room and furniture boards by their world boxes.
  std::vector<Eigen::AlignedBox3d> boxes(scene.links.size());
  for (std::size_t l = 0; l < scene.links.size(); ++l) boxes[l] = own_box(scene, poses, int(l));
  const BoxGrid grid(boxes);
  const Eigen::AlignedBox3d scene_box = world_bounds(scene, model_from_world);
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    Link& link = scene.links[l];
    if (link.type != ObjectType::None || on_front[l] || link.visuals.empty() || boxes[l].isEmpty()) continue;
    const Eigen::Vector3d size = boxes[l].sizes();
    const double low = boxes[l].min().z(), high = boxes[l].max().z();
    const double thin = std::min(size.x(), size.y()), wide = std::max(size.x(), size.y());
    const bool around_the_rest =
        (size.head<2>().array() >= 0.8 * scene_box.sizes().head<2>().array()).all() && wide >= 3;
    if (size.z() >= 1.8 && thin <= 0.35 && wide >= 0.8) {
      set(int(l), ObjectType::Wall, "a tall thin board");
    } else if (size.z() >= 1.8 && low <= 0.1 && around_the_rest && link.visuals.size() == 1 &&
               link.visuals[0].shape == Shape::Mesh) {
      set(int(l), ObjectType::Wall, "one tall mesh around the rest of the model: its own walls");
    } else if (size.z() <= 0.2 && thin >= 1.5 && high <= 0.05) {
      set(int(l), ObjectType::Floor, "a large flat part at the bottom");
    } else if (size.z() <= 0.2 && thin >= 1.5 && low >= 2.0) {
      set(int(l), ObjectType::Ceiling, "a large flat part overhead");
    } else if (size.z() <= 0.06 && size.z() >= 0.01 && thin >= 0.15) {  // thinner plates are decals (a sink, a stove)
      link.type = board_type(scene, poses, boxes, grid, l);
      link.type_reason = link.type == ObjectType::CounterTop ? "a board over fronts"
                         : link.type == ObjectType::Table    ? "a board at table height with open space around"
                         : link.type == ObjectType::Shelf
                             ? "a board between side boards, or too small or high for a table"
                             : "";
    }
  }
  // 4. A solid block's free top is a support surface too (the IAS model's 0.555 m "cuboid"):
  // 0.05 m2 or more, in the band a robot reaches, with nothing standing on most of it.
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    Link& link = scene.links[l];
    if (link.type != ObjectType::None || on_front[l] || link.visuals.empty() || boxes[l].isEmpty()) continue;
    const Eigen::AlignedBox3d& box = boxes[l];
    const Eigen::Vector3d size = box.sizes();
    if (size.z() <= 0.06 || std::min(size.x(), size.y()) < 0.15 || size.x() * size.y() < 0.05 || box.max().z() < 0.3 || box.max().z() > 2.2) continue;
    double covered = 0;
    for (std::size_t o : grid.near(box.min().head<2>(), box.max().head<2>(), 0.0)) {
      if (o == l || boxes[o].isEmpty() || std::abs(boxes[o].min().z() - box.max().z()) > 0.03) continue;
      const Eigen::Vector2d lo = box.min().head<2>().cwiseMax(boxes[o].min().head<2>()), hi = box.max().head<2>().cwiseMin(boxes[o].max().head<2>());
      if ((hi.array() > lo.array()).all()) covered += (hi - lo).prod();
    }
    if (covered >= 0.5 * size.x() * size.y()) continue;
    // Its top is a counter top at working height over fronts, whatever the block's thickness.
    if (!solid_top(scene.links[l], poses[l], box)) {
      link.type_reason = "its top is no surface (a basin, a backrest: less than 70 % of it is at its top)";
      continue;
    }
    if (box.max().z() >= 0.6 && box.max().z() <= 1.1 && fronts_below(scene, boxes, grid, l) &&
        !behind_a_front(scene, poses, boxes, grid, l))
      set(int(l), ObjectType::CounterTop, "the free top of a block over fronts at working height");
    else if (box.max().z() >= 0.6 && box.max().z() <= 1.1 && size.x() * size.y() >= 0.25 &&
             on_legs(link, poses[l], box) && !enclosed_by_sides(boxes, grid, l))
      set(int(l), ObjectType::Table,
          "the free top of a block at table height with open space around (a table with its legs)");
    else
      set(int(l), ObjectType::Shelf, "the free top of a block");
  }
}

namespace {

// Which of the model's four sides (x min, x max, y min, y max) have a wall of its own: one
// within 30 cm of the side along half its length.
std::array<bool, 4> sides_with_own_walls(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses,
                                         const Eigen::AlignedBox3d& bounds) {
  std::array<bool, 4> sides = {false, false, false, false};
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    if (scene.links[l].type != ObjectType::Wall) continue;
    const auto box = own_box(scene, poses, int(l));
    for (int axis = 0; axis < 2; ++axis) {
      const int other = 1 - axis;
      if (box.sizes()[other] < 0.5 * bounds.sizes()[other]) continue;
      sides[2 * axis] = sides[2 * axis] || box.min()[axis] <= bounds.min()[axis] + 0.3;
      sides[2 * axis + 1] = sides[2 * axis + 1] || box.max()[axis] >= bounds.max()[axis] - 0.3;
    }
  }
  return sides;
}

// A front's box and the direction it opens in (its centre's first motion).
struct FrontOpening {
  Eigen::AlignedBox3d box;
  Eigen::Vector3d direction;
};

// Both in the room's frame (`poses` are in it).
std::vector<FrontOpening> front_openings(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses,
                                         const Eigen::Isometry3d& world_from_room) {
  std::vector<FrontOpening> out;
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    const ObjectType type = scene.links[l].type;
    if (type != ObjectType::Drawer && type != ObjectType::Door) continue;
    const auto box = own_box(scene, poses, int(l));
    int joint = scene.links[l].parent_joint;
    while (joint >= 0 && scene.joints[joint].type == JointType::Fixed)
      joint = scene.links[scene.joints[joint].parent].parent_joint;
    if (box.isEmpty() || joint < 0) continue;
    out.push_back({box, world_from_room.linear().transpose() *
                            opening_direction(scene, joint, int(l), world_from_room * box.center())});
  }
  return out;
}

// Whether the furniture along a side stands with its back to it: some front within a cabinet's
// depth of the side opens away from it, and none opens towards it.
bool backs_to_side(const std::vector<FrontOpening>& fronts, const Eigen::AlignedBox3d& bounds, int side) {
  const int axis = side / 2;
  const double outward = side % 2 ? 1.0 : -1.0, edge = side % 2 ? bounds.max()[axis] : bounds.min()[axis];
  bool inward = false;
  for (const auto& front : fronts) {
    if (std::abs(front.box.center()[axis] - edge) > 0.9) continue;
    const double facing = outward * front.direction[axis];
    if (facing > 0.7) return false;
    inward = inward || facing < -0.7;
  }
  return inward;
}

}  // namespace

void enclose_in_room(Scene& scene, double margin, double height) {
  bool floor = false, ceiling = false;
  for (const auto& link : scene.links) {
    floor |= link.type == ObjectType::Floor;
    ceiling |= link.type == ObjectType::Ceiling;
  }
  // The room is laid out in the model's own axes (poses and bounds in that frame).
  const Eigen::Isometry3d world_from_room = world_from_model(scene);
  auto poses = scene.world_from_link();
  for (auto& pose : poses) pose = world_from_room.inverse() * pose;
  const auto bounds = world_bounds(scene, world_from_room.inverse());
  // A model with its own walls on all four sides (a flat's one mesh, or a kitchen's four boards) gets a
  // floor and a ceiling under and over them, no second room. Otherwise the added walls stand
  // `margin` beyond the furniture, except right behind a side's own wall or behind furniture
  // whose backs face the side: a robot is never parked in a strip behind the kitchen, where it
  // sees only the added wall and the furniture's backs (scan matching there jumps between them).
  const auto own = sides_with_own_walls(scene, poses, bounds);
  const bool walls = std::all_of(own.begin(), own.end(), [](bool side) { return side; });
  std::array<double, 4> gap{};
  const auto fronts = walls ? std::vector<FrontOpening>{} : front_openings(scene, poses, world_from_room);
  for (int side = 0; side < 4; ++side)
    gap[side] = walls || own[side] || backs_to_side(fronts, bounds, side) ? 0.0 : margin;
  const Eigen::Vector2d lo = bounds.min().head<2>() - Eigen::Vector2d(gap[0], gap[2]);
  const Eigen::Vector2d hi = bounds.max().head<2>() + Eigen::Vector2d(gap[1], gap[3]);
  const double top = std::max(height, bounds.max().z() + 0.05), t = 0.1;
  const int root = scene.root();
  auto add = [&](const std::string& name, ObjectType type, const Eigen::Vector3d& centre, const Eigen::Vector3d& size, std::uint32_t rgb) {
    Joint j;
    j.name = name + "_joint";
    j.parent = root;
    j.child = int(scene.links.size());
    j.parent_from_joint = world_from_room * Eigen::Translation3d(centre);
    Visual v;
    v.size = size;
    v.rgb = rgb;
    scene.links.push_back({name, {v}, int(scene.joints.size()), type});
    scene.links.back().type_reason = "added around the model, which has none";
    scene.joints.push_back(j);
  };
  const Eigen::Vector2d mid = (lo + hi) / 2, span = hi - lo;
  const std::uint32_t wall = pack_rgb(238, 236, 228);
  if (!floor) add("room_floor", ObjectType::Floor, {mid.x(), mid.y(), -0.025}, {span.x() + 2 * t, span.y() + 2 * t, 0.05}, pack_rgb(140, 108, 78));
  if (!ceiling) add("room_ceiling", ObjectType::Ceiling, {mid.x(), mid.y(), top + 0.025}, {span.x() + 2 * t, span.y() + 2 * t, 0.05}, pack_rgb(250, 250, 250));
  if (walls) return;
  add("room_wall_south", ObjectType::Wall, {mid.x(), lo.y() - t / 2, top / 2}, {span.x() + 2 * t, t, top}, wall);
  add("room_wall_north", ObjectType::Wall, {mid.x(), hi.y() + t / 2, top / 2}, {span.x() + 2 * t, t, top}, wall);
  add("room_wall_west", ObjectType::Wall, {lo.x() - t / 2, mid.y(), top / 2}, {t, span.y(), top}, wall);
  add("room_wall_east", ObjectType::Wall, {hi.x() + t / 2, mid.y(), top / 2}, {t, span.y(), top}, wall);
}

}  // namespace semap::simulate
