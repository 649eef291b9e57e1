#pragma once
// The semantic object map (Blodow et al. VI): furniture objects with a type, a box (pose and
// extents), a joint to their parent and their parts, in the registered map's frame. Written by
// semap-map, read by semap-export, semap-query and semap-evaluate (docs/artifacts.md `map`).
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace semap {
class H5File;
}

namespace semap::semantic_map {

// KnowRob's classes (Drawer, Cupboard, ..., the fronts are its Door) and semap's Kitchenette:
// a counter top with the containers under it, one furniture piece.
enum class ObjectType {
  Kitchenette, Drawer, Cupboard, Refrigerator, Oven, Dishwasher, Door, Handle, ControlKnob,
  CounterTop, Table, Shelf, Wall, Floor, Ceiling
};
std::string to_string(ObjectType type);
ObjectType parse_object_type(const std::string& name);  // InputError naming it when unknown
// Containers open (a drawer, a cupboard and its kinds); the query's StorageConstruct.
bool is_container(ObjectType type);
// The taxonomy the map's types sit in (KnowRob's names; StorageConstruct holds drawers and
// cupboards of every kind): every class name, and a class's superclass ("" for Thing).
std::vector<std::string> class_names();
std::string superclass(const std::string& name);  // InputError naming it when unknown
bool is_horizontal_surface(ObjectType type);

enum class JointType { None, Fixed, Prismatic, Revolute };
std::string to_string(JointType type);

// How an object moves against its parent: a drawer slides out of nothing (its parent is the
// kitchenette), a door turns about its hinge. In the map frame.
struct Joint {
  JointType type = JointType::None;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();    // prismatic: opening direction; revolute: hinge axis, right-handed with the opening
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // a point on the hinge (revolute), the closed front's centre (prismatic)
  double lower = 0, upper = 0;                       // m or rad: from closed to as far as it was seen open
  std::string source;                                // the interaction it was learned from
};

struct MapObject {
  std::string name;  // unique, e.g. drawer_2
  ObjectType type = ObjectType::Door;
  // The box: x its depth (pointing out of the furniture, towards the room), y its width, z its
  // height (up), as KnowRob's depthOfObject, widthOfObject, heightOfObject.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();  // depth, width, height (m)
  int parent = -1;  // the object it is a part of; -1: the map itself
  Joint joint;      // to its parent
  std::string evidence;  // what the type rests on
};

struct SemanticMap {
  std::vector<MapObject> objects;
  std::vector<std::string> missing;  // what the inputs did not give, one line each
  std::int64_t timepoint = 0;        // unix seconds of the recording (KnowRob's timepoint_<seconds>)
  std::vector<int> parts(int object) const;            // the objects whose parent it is, in order
  int find(const std::string& name) const;             // -1 when there is none
};

void write_semantic_map(H5File& file, const SemanticMap& map);
// InputError naming the file when it is not a map or is inconsistent (parents out of range,
// cycles, non-rigid poses).
SemanticMap read_semantic_map(const std::filesystem::path& path);

}  // namespace semap::semantic_map
