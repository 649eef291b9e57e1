#include "truth.hpp"

#include <cmath>
#include <map>

#include "box_grid.hpp"

namespace semap::simulate {
namespace {

// The typed link a link belongs to: itself if typed, else the nearest typed ancestor reached
// through fixed joints only (a moving untyped link starts an object of its own kind).
int owner_link(const Scene& scene, int link) {
  while (link >= 0) {
    if (scene.links[link].type != ObjectType::None) return link;
    const int j = scene.links[link].parent_joint;
    if (j < 0 || scene.joints[j].type != JointType::Fixed) return -1;
    link = scene.joints[j].parent;
  }
  return -1;
}

// The door's extents along its width (horizontal, across the hinge-free direction) and height.
struct DoorFace {
  Eigen::Vector3d centre, width_axis;
  double width = 0, height = 0, bottom = 0, top = 0;
};

DoorFace door_face(const TruthObject& door) {
  DoorFace f;
  f.centre = door.pose.translation();
  const Eigen::Matrix3d r = door.pose.linear();
  double best_width = -1;
  for (int k = 0; k < 3; ++k) {
    const double reach_z = std::abs(r.col(k).z()) * door.extents[k];
    f.top += reach_z / 2, f.bottom -= reach_z / 2;
    // The widest horizontal axis is the width; the thinnest is the door's depth.
    if (std::abs(r.col(k).z()) < 0.5 && door.extents[k] > best_width)
      best_width = door.extents[k], f.width_axis = r.col(k);
  }
  f.width = std::max(0.0, best_width);
  f.height = f.top - f.bottom;
  f.top += f.centre.z(), f.bottom += f.centre.z();
  return f;
}

// Whether a knob sits on the door or up to 35 cm above it, within its width (an oven's panel).
bool knob_controls(const TruthObject& knob, const TruthObject& door) {
  const DoorFace f = door_face(door);
  const Eigen::Vector3d k = knob.pose.translation();
  const double across = std::abs((k - f.centre).dot(f.width_axis));
  Eigen::Vector3d depth = f.width_axis.cross(Eigen::Vector3d::UnitZ());
  const double out = std::abs((k - f.centre).dot(depth.normalized()));
  return across <= f.width / 2 && k.z() >= f.bottom && k.z() <= f.top + 0.35 && out <= 0.15;
}

// The knobs a door's face controls (knob_controls), by the grid.
// (A model of 50 000 doors and knobs would cost their product without the grid.)
std::vector<int> knobs_over(const std::vector<TruthObject>& objects, const BoxGrid& knobs, const TruthObject& door) {
  const DoorFace f = door_face(door);
  const Eigen::Vector2d centre = f.centre.head<2>(), reach = Eigen::Vector2d::Constant(f.width / 2 + 0.2);
  std::vector<int> out;
  for (const std::size_t k : knobs.near(centre - reach, centre + reach, 0.0))
    if (objects[k].type == ObjectType::Knob && knob_controls(objects[k], door)) out.push_back(int(k));
  return out;
}

std::string container_kind(const Scene& scene, const std::vector<TruthObject>& objects, const BoxGrid& knobs,
                           const TruthObject& front) {
  if (!scene.links[front.link].container.empty()) return scene.links[front.link].container;
  if (front.type == ObjectType::Drawer) return "drawer";
  if (!front.joint) return "unknown";
  const DoorFace f = door_face(front);
  if (std::abs(front.joint->axis.z()) > 0.5) return f.height < kTallestCupboardDoor ? "cupboard" : "unknown";
  if (front.joint->origin.z() > f.centre.z()) return "cupboard";  // a flap hinged at its top
  return knobs_over(objects, knobs, front).empty() ? "dishwasher" : "oven";
}

}  // namespace

std::vector<int> object_of_link(const Scene& scene) {
  std::map<int, int> index_of_owner;
  int next = 0;
  for (std::size_t l = 0; l < scene.links.size(); ++l)
    if (scene.links[l].type != ObjectType::None) index_of_owner[int(l)] = next++;
  std::vector<int> out(scene.links.size(), -1);
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    const int owner = owner_link(scene, int(l));
    if (owner >= 0) out[l] = index_of_owner[owner];
  }
  return out;
}

std::vector<TruthObject> truth_objects(const Scene& scene) {
  const auto poses = scene.world_from_link();
  const auto owner = object_of_link(scene);
  std::vector<TruthObject> objects;
  std::vector<Eigen::AlignedBox3d> boxes;  // in the owner link's frame
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    if (scene.links[l].type == ObjectType::None) continue;
    TruthObject o;
    o.id = scene.links[l].name;
    o.type = scene.links[l].type;
    o.link = int(l);
    objects.push_back(o);
    boxes.emplace_back();
  }
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    const int o = owner[l];
    if (o < 0) continue;
    const Eigen::Isometry3d owner_from_link = poses[objects[o].link].inverse() * poses[l];
    for (const auto& v : scene.links[l].visuals) {
      const auto box = visual_bounds(v);
      boxes[o].extend(transformed_box(box, owner_from_link));
    }
  }
  for (std::size_t o = 0; o < objects.size(); ++o) {
    auto& obj = objects[o];
    const Eigen::Isometry3d& world_from_link = poses[obj.link];
    if (boxes[o].isEmpty()) boxes[o].extend(Eigen::Vector3d::Zero());
    obj.pose = world_from_link * Eigen::Translation3d(boxes[o].center());
    obj.extents = boxes[o].sizes();
    // The enclosing object: the owner of the nearest ancestor link in another object.
    int j = scene.links[obj.link].parent_joint;
    while (j >= 0) {
      const Joint& joint = scene.joints[j];
      if (!obj.joint && joint.type != JointType::Fixed && (obj.type == ObjectType::Drawer || obj.type == ObjectType::Door)) {
        TruthJoint t;
        t.name = joint.name;
        t.type = joint.type == JointType::Prismatic ? "prismatic" : joint.type == JointType::Revolute ? "revolute" : "continuous";
        const Eigen::Isometry3d world_from_joint = poses[joint.parent] * joint.parent_from_joint;
        t.axis = (world_from_joint.linear() * joint.axis).normalized();
        t.origin = world_from_joint.translation();
        t.lower = joint.lower;
        t.upper = joint.upper;
        t.value = joint.value;
        obj.joint = t;
      }
      const int parent_owner = owner[joint.parent];
      if (parent_owner >= 0 && parent_owner != int(o)) {
        obj.parent = parent_owner;
        break;
      }
      j = scene.links[joint.parent].parent_joint;
    }
  }
  std::vector<Eigen::AlignedBox3d> knob_points(objects.size());  // empty but for knobs: the grid holds those alone
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].type == ObjectType::Knob) knob_points[i].extend(objects[i].pose.translation());
  const BoxGrid knobs(knob_points);
  for (auto& o : objects)
    if (o.type == ObjectType::Drawer || o.type == ObjectType::Door)
      o.container = container_kind(scene, objects, knobs, o);
  // A knob belongs to its front, or to the first oven door it sits over (an oven's panel).
  for (auto& o : objects)
    if (o.type == ObjectType::Knob && o.parent >= 0 &&
        (objects[o.parent].type == ObjectType::Drawer || objects[o.parent].type == ObjectType::Door))
      o.front = o.parent;
  for (std::size_t f = 0; f < objects.size(); ++f)
    if (objects[f].type == ObjectType::Door && objects[f].container == "oven")
      for (const int k : knobs_over(objects, knobs, objects[f]))
        if (objects[std::size_t(k)].front < 0) objects[std::size_t(k)].front = int(f);
  return objects;
}

}  // namespace semap::simulate
