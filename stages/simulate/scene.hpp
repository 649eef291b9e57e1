#pragma once
// The simulator's world: links with visual geometry and colours, joined by fixed, prismatic,
// revolute and continuous joints (URDF's model). Generated kitchens and URDF scenes both
// become a Scene; the truth (object types, boxes, joints) is derived from it.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace semap::simulate {

enum class Shape { Box, Cylinder, Sphere, Mesh };

struct Visual {
  Shape shape = Shape::Box;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: x y z; cylinder: radius, length, -; sphere: radius
  std::vector<Eigen::Vector3f> vertices;           // mesh, in the visual's frame
  std::vector<Eigen::Vector3i> triangles;
  Eigen::Isometry3d link_from_visual = Eigen::Isometry3d::Identity();
  std::uint32_t rgb = 0x808080;
  // mesh: a colour per triangle from the mesh file's materials (empty: `rgb` for all)
  std::vector<std::uint32_t> triangle_rgb;
};

enum class JointType { Fixed, Prismatic, Revolute, Continuous };

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent = -1;  // link indices
  int child = -1;
  Eigen::Isometry3d parent_from_joint = Eigen::Isometry3d::Identity();  // URDF <origin>
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();                      // in the joint frame
  double lower = 0, upper = 0;                                          // m or rad
  double value = 0;                                                     // how far it is open
};

// Semantic types of the truth (issue 3): what the pipeline is measured against.
// Unknown: a moving part that the model's structure does not make a front, knob or handle (a tap,
// a lift); the truth lists it and the evaluations leave it out rather than guess from its name.
enum class ObjectType {
  None,
  Drawer,
  Door,
  Handle,
  Knob,
  CounterTop,
  Table,
  Shelf,
  Wall,
  Floor,
  Ceiling,
  Appliance,
  Unknown
};
std::string to_string(ObjectType type);

struct Link {
  std::string name;
  std::vector<Visual> visuals;
  int parent_joint = -1;  // joint whose child this link is; -1 for the root
  ObjectType type = ObjectType::None;  // set by the generator, or by classify() for URDF scenes
  std::string type_reason;             // the rule that typed it (classify), for the dataset's parts table
  // A front's container when its maker knows it (the generator's refrigerator); empty: from the
  // structure (truth.cpp's container_kind).
  std::string container;
};

struct Scene {
  std::string name;
  std::vector<Link> links;
  std::vector<Joint> joints;

  int root() const;
  int find_link(const std::string& name) const;  // -1 if absent
  // World pose of every link for the joints' current values.
  std::vector<Eigen::Isometry3d> world_from_link() const;
  // Joint motion: transform of the child frame relative to the joint frame at `value`.
  static Eigen::Isometry3d joint_motion(const Joint& joint, double value);
  void set_joint_value(const std::string& joint, double value);  // clamped to the limits
};

// A box, cylinder or sphere visual's extent in its own frame (not for meshes).
Eigen::AlignedBox3d primitive_extent(const Visual& visual);
// The visual's bounding box in its link's frame.
Eigen::AlignedBox3d visual_bounds(const Visual& visual);

// Axis-aligned box of the scene's geometry in the world, or in another frame (for the room
// outline, scan poses).
Eigen::AlignedBox3d world_bounds(const Scene& scene,
                                 const Eigen::Isometry3d& frame_from_world = Eigen::Isometry3d::Identity());

// The yaw, within 45 degrees either way, that the model's vertical faces mostly face along (by
// area, modulo 90 degrees): a kitchen laid out at 30 degrees in its map's frame has 30 degrees;
// a model within half a degree of the world's axes has 0. Its boards and its room are judged
// in that frame (world_from_model), not in the world's axes.
// Within this of the world's axes a model (model_yaw) or a box (the floor grid) is taken along them.
inline constexpr double kAlongAxesRad = 0.5 * M_PI / 180;
double model_yaw(const Scene& scene);
Eigen::Isometry3d world_from_model(const Scene& scene);

// The world-frame triangles of every visual, with the link each came from.
struct TriangleSoup {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<std::uint32_t> triangle_link;
  std::vector<std::uint32_t> triangle_rgb;
};
TriangleSoup tessellate(const Scene& scene, int cylinder_segments = 24);

// A link's visuals as one triangle mesh in the link's frame (its first visual's colour): a part
// as most labs' models give it.
Visual merged_mesh(const std::vector<Visual>& visuals, int cylinder_segments = 24);

}  // namespace semap::simulate
