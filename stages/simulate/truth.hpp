#pragma once
// Exact truth from a scene: the objects a semantic map should contain (type, box, pose, joint,
// parent), and which object every scene link belongs to (for per-point labels).
#include <optional>
#include <string>
#include <vector>

#include "scene.hpp"

namespace semap::simulate {

struct TruthJoint {
  std::string name;
  std::string type;            // prismatic, revolute, continuous
  Eigen::Vector3d axis;        // world frame, unit
  Eigen::Vector3d origin;      // world point on the axis (the hinge line for doors)
  double lower = 0, upper = 0, value = 0;
};

struct TruthObject {
  std::string id;              // the link's name
  ObjectType type = ObjectType::None;
  Eigen::Isometry3d pose;      // world from box centre (axes of the link)
  Eigen::Vector3d extents;     // box size along the pose's x, y, z (m)
  std::optional<TruthJoint> joint;
  int parent = -1;             // index of the enclosing object (a handle's front), -1 if none
  int link = -1;
  // Fronts: the container they open (drawer, cupboard, oven, dishwasher, refrigerator, or unknown
  // where the structure cannot tell a refrigerator's tall door from a tall cupboard's).
  std::string container;
  int front = -1;  // knobs: the front they belong to (theirs, or the appliance door below), -1 if none
};

// A front door's container from its hinge: a side-hinged door under 0.9 m is a cupboard's; a
// bottom-hinged one an oven's when knobs sit on or above it, else a dishwasher's; a top-hinged
// one a cupboard's flap. 0.9 m is the map's refrigerator rule (map.fridge_min_height).
constexpr double kTallestCupboardDoor = 0.9;

// One object per typed link; untyped links attached by fixed joints count to the typed link
// above them (a drawer's sides and bottom are part of the drawer).
std::vector<TruthObject> truth_objects(const Scene& scene);
// For every link, the index of the object it belongs to, or -1.
std::vector<int> object_of_link(const Scene& scene);

}  // namespace semap::simulate
