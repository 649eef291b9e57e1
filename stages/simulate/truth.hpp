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
};

// One object per typed link; untyped links attached by fixed joints count to the typed link
// above them (a drawer's sides and bottom are part of the drawer).
std::vector<TruthObject> truth_objects(const Scene& scene);
// For every link, the index of the object it belongs to, or -1.
std::vector<int> object_of_link(const Scene& scene);

}  // namespace semap::simulate
