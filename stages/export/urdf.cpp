// The map as URDF: one link per object, its box in its joint's frame, and a joint to its
// parent: what a simulator needs to open the drawers and doors it learned.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>

#include "export.hpp"

namespace semap::map_export {
namespace sm = semantic_map;
namespace {

std::string number(double v) { return fmt::format("{}", std::abs(v) < 1e-12 ? 0.0 : v); }

std::string xyz(const Eigen::Vector3d& v) { return number(v.x()) + " " + number(v.y()) + " " + number(v.z()); }

// URDF's fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d rpy(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  if (std::abs(r(2, 0)) > 1 - 1e-9) return {std::atan2(-r(1, 2), r(1, 1)), pitch, 0.0};
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

std::string origin(const Eigen::Isometry3d& t) {
  return fmt::format("<origin xyz=\"{}\" rpy=\"{}\"/>", xyz(t.translation()), xyz(rpy(t.linear())));
}

// An object's joint frame: its box frame, moved onto the hinge for a door (URDF turns a link
// about an axis through its joint frame's origin).
Eigen::Isometry3d joint_frame(const sm::MapObject& o) {
  Eigen::Isometry3d frame = o.pose;
  if (o.joint.type == sm::JointType::Revolute) {
    const Eigen::Vector3d a = o.joint.axis.normalized(), c = o.pose.translation();
    frame.translation() = o.joint.origin + (c - o.joint.origin).dot(a) * a;
  }
  return frame;
}

}  // namespace

std::string to_urdf(const sm::SemanticMap& map, const std::string& robot_name) {
  std::string out = fmt::format("<?xml version=\"1.0\"?>\n<robot name=\"{}\">\n  <link name=\"map\"/>\n", robot_name);
  std::vector<Eigen::Isometry3d> frames;
  for (const auto& o : map.objects) frames.push_back(joint_frame(o));
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    const auto& o = map.objects[i];
    const Eigen::Vector3d size = o.extents.cwiseMax(0.001);  // boxes need a size; a door's face has none
    const std::string box = fmt::format("{}<geometry><box size=\"{}\"/></geometry>", origin(frames[i].inverse() * o.pose), xyz(size));
    // Inertia of a solid box of 1 kg: simulators need mass to move a link.
    const double m = 1.0;
    const Eigen::Vector3d s2 = size.cwiseProduct(size);
    out += fmt::format("  <link name=\"{}\">\n    <visual>{}</visual>\n    <collision>{}</collision>\n"
                       "    <inertial>{}<mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial>\n  </link>\n",
                       o.name, box, box, origin(frames[i].inverse() * o.pose), number(m), number(m * (s2.y() + s2.z()) / 12),
                       number(m * (s2.x() + s2.z()) / 12), number(m * (s2.x() + s2.y()) / 12));
    const Eigen::Isometry3d parent_frame = o.parent >= 0 ? frames[std::size_t(o.parent)] : Eigen::Isometry3d::Identity();
    const std::string parent = o.parent >= 0 ? map.objects[std::size_t(o.parent)].name : "map";
    const char* type = o.joint.type == sm::JointType::Prismatic ? "prismatic" : o.joint.type == sm::JointType::Revolute ? "revolute" : "fixed";
    out += fmt::format("  <joint name=\"{}_joint\" type=\"{}\">\n    <parent link=\"{}\"/>\n    <child link=\"{}\"/>\n    {}\n", o.name, type,
                       parent, o.name, origin(parent_frame.inverse() * frames[i]));
    if (o.joint.type == sm::JointType::Prismatic || o.joint.type == sm::JointType::Revolute)
      out += fmt::format("    <axis xyz=\"{}\"/>\n    <limit lower=\"{}\" upper=\"{}\" effort=\"100\" velocity=\"1\"/>\n",
                         xyz(frames[i].linear().transpose() * o.joint.axis.normalized()), number(o.joint.lower), number(o.joint.upper));
    out += "  </joint>\n";
  }
  out += "</robot>\n";
  return out;
}

std::string to_json(const sm::SemanticMap& map) {
  using nlohmann::ordered_json;
  ordered_json objects = ordered_json::array();
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    const auto& o = map.objects[i];
    ordered_json rotation = ordered_json::array();
    for (int r = 0; r < 3; ++r) rotation.push_back({o.pose.linear()(r, 0), o.pose.linear()(r, 1), o.pose.linear()(r, 2)});
    ordered_json parts = ordered_json::array();
    for (int p : map.parts(int(i))) parts.push_back(map.objects[std::size_t(p)].name);
    ordered_json joint = nullptr;
    if (o.joint.type != sm::JointType::None) {
      joint = {{"type", sm::to_string(o.joint.type)}};
      if (o.joint.type == sm::JointType::Prismatic || o.joint.type == sm::JointType::Revolute) {
        joint["axis"] = {o.joint.axis.x(), o.joint.axis.y(), o.joint.axis.z()};
        joint["origin"] = {o.joint.origin.x(), o.joint.origin.y(), o.joint.origin.z()};
        joint["lower"] = o.joint.lower;
        joint["upper"] = o.joint.upper;
        joint["learned_from"] = o.joint.source;
      }
    }
    objects.push_back({{"name", o.name},
                       {"type", sm::to_string(o.type)},
                       {"parent", o.parent >= 0 ? ordered_json(map.objects[std::size_t(o.parent)].name) : ordered_json(nullptr)},
                       {"parts", parts},
                       {"position", {o.pose.translation().x(), o.pose.translation().y(), o.pose.translation().z()}},
                       {"rotation", rotation},
                       {"depth", o.extents.x()},
                       {"width", o.extents.y()},
                       {"height", o.extents.z()},
                       {"joint", joint},
                       {"evidence", o.evidence}});
  }
  const ordered_json doc = {{"timepoint", map.timepoint}, {"objects", objects}, {"missing", map.missing}};
  return doc.dump(1) + "\n";
}

}  // namespace semap::map_export
