#include "scene.hpp"

#include <cmath>
#include <map>

#include "semap/common/error.hpp"

namespace semap::simulate {

std::string to_string(ObjectType type) {
  switch (type) {
    case ObjectType::None: return "none";
    case ObjectType::Drawer: return "drawer";
    case ObjectType::Door: return "door";
    case ObjectType::Handle: return "handle";
    case ObjectType::Knob: return "knob";
    case ObjectType::CounterTop: return "counter_top";
    case ObjectType::Table: return "table";
    case ObjectType::Shelf: return "shelf";
    case ObjectType::Wall: return "wall";
    case ObjectType::Floor: return "floor";
    case ObjectType::Ceiling: return "ceiling";
    case ObjectType::Appliance: return "appliance";
    case ObjectType::Unknown:
      return "unknown";
  }
  return "none";
}

int Scene::root() const {
  int root = -1;
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].parent_joint < 0) {
      if (root >= 0) throw InternalError("scene " + name + " has two roots: " + links[root].name + " and " + links[i].name);
      root = int(i);
    }
  }
  if (root < 0) throw InternalError("scene " + name + " has no root link");
  return root;
}

int Scene::find_link(const std::string& link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i)
    if (links[i].name == link_name) return int(i);
  return -1;
}

Eigen::Isometry3d Scene::joint_motion(const Joint& joint, double value) {
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d axis = joint.axis.normalized();
  switch (joint.type) {
    case JointType::Fixed: break;
    case JointType::Prismatic: motion.translation() = value * axis; break;
    case JointType::Revolute:
    case JointType::Continuous: motion.linear() = Eigen::AngleAxisd(value, axis).toRotationMatrix(); break;
  }
  return motion;
}

std::vector<Eigen::Isometry3d> Scene::world_from_link() const {
  std::vector<Eigen::Isometry3d> poses(links.size(), Eigen::Isometry3d::Identity());
  std::vector<int> state(links.size(), 0);  // 0 unvisited, 1 in progress, 2 done
  // Iterative depth-first resolution, so deep chains and cycles are handled without recursion.
  for (std::size_t start = 0; start < links.size(); ++start) {
    std::vector<int> stack = {int(start)};
    while (!stack.empty()) {
      const int link = stack.back();
      if (state[link] == 2) {
        stack.pop_back();
        continue;
      }
      const int j = links[link].parent_joint;
      if (j < 0) {
        state[link] = 2;
        stack.pop_back();
        continue;
      }
      const int parent = joints[j].parent;
      if (state[parent] != 2) {
        if (state[parent] == 1) throw InternalError("scene " + name + " has a kinematic cycle at link " + links[link].name);
        state[link] = 1;
        stack.push_back(parent);
        continue;
      }
      poses[link] = poses[parent] * joints[j].parent_from_joint * joint_motion(joints[j], joints[j].value);
      state[link] = 2;
      stack.pop_back();
    }
  }
  return poses;
}

void Scene::set_joint_value(const std::string& joint_name, double value) {
  for (auto& j : joints) {
    if (j.name != joint_name) continue;
    if (j.type == JointType::Fixed) throw InputError("", "joint " + joint_name + " is fixed and cannot be opened");
    j.value = j.type == JointType::Continuous ? value : std::clamp(value, j.lower, j.upper);
    return;
  }
  throw InputError("", "scene " + name + " has no joint " + joint_name);
}

namespace {

void add_box(TriangleSoup& soup, const Eigen::Isometry3d& world_from_visual, const Eigen::Vector3d& size) {
  const auto base = int(soup.vertices.size());
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5);
    soup.vertices.push_back((world_from_visual * corner.cwiseProduct(size)).cast<float>());
  }
  static const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) soup.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
}

void add_cylinder(TriangleSoup& soup, const Eigen::Isometry3d& world_from_visual, double radius, double length, int segments) {
  // URDF cylinders run along their z axis, centred on the origin.
  const auto base = int(soup.vertices.size());
  for (int end = 0; end < 2; ++end) {
    const double z = end ? length / 2 : -length / 2;
    soup.vertices.push_back((world_from_visual * Eigen::Vector3d(0, 0, z)).cast<float>());
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * M_PI * s / segments;
      soup.vertices.push_back((world_from_visual * Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), z)).cast<float>());
    }
  }
  const int top = base + segments + 1;
  for (int s = 0; s < segments; ++s) {
    const int a = s + 1, b = (s + 1) % segments + 1;
    soup.triangles.emplace_back(base, base + b, base + a);
    soup.triangles.emplace_back(top, top + a, top + b);
    soup.triangles.emplace_back(base + a, base + b, top + a);
    soup.triangles.emplace_back(base + b, top + b, top + a);
  }
}

void add_sphere(TriangleSoup& soup, const Eigen::Isometry3d& world_from_visual, double radius, int segments) {
  const int rings = segments / 2;
  const auto base = int(soup.vertices.size());
  for (int r = 0; r <= rings; ++r) {
    const double theta = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      const Eigen::Vector3d p(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      soup.vertices.push_back((world_from_visual * (radius * p)).cast<float>());
    }
  }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = base + r * segments + s, b = base + r * segments + (s + 1) % segments;
      const int c = a + segments, d = b + segments;
      soup.triangles.emplace_back(a, c, b);
      soup.triangles.emplace_back(b, c, d);
    }
}

}  // namespace

Visual merged_mesh(const std::vector<Visual>& visuals, int cylinder_segments) {
  Scene one;
  one.links.push_back({"part", visuals, -1, ObjectType::None});
  const TriangleSoup soup = tessellate(one, cylinder_segments);
  Visual mesh;
  mesh.shape = Shape::Mesh;
  mesh.vertices = soup.vertices;
  mesh.triangles = soup.triangles;
  mesh.rgb = visuals.empty() ? mesh.rgb : visuals.front().rgb;
  return mesh;
}

TriangleSoup tessellate(const Scene& scene, int cylinder_segments) {
  TriangleSoup soup;
  const auto poses = scene.world_from_link();
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    for (const auto& v : scene.links[l].visuals) {
      const Eigen::Isometry3d world_from_visual = poses[l] * v.link_from_visual;
      switch (v.shape) {
        case Shape::Box: add_box(soup, world_from_visual, v.size); break;
        case Shape::Cylinder: add_cylinder(soup, world_from_visual, v.size.x(), v.size.y(), cylinder_segments); break;
        case Shape::Sphere: add_sphere(soup, world_from_visual, v.size.x(), cylinder_segments); break;
        case Shape::Mesh: {
          const auto base = int(soup.vertices.size());
          for (const auto& p : v.vertices) soup.vertices.push_back((world_from_visual * p.cast<double>()).cast<float>());
          for (const auto& t : v.triangles) soup.triangles.emplace_back(t + Eigen::Vector3i::Constant(base));
          if (v.triangle_rgb.size() == v.triangles.size()) soup.triangle_rgb.insert(soup.triangle_rgb.end(), v.triangle_rgb.begin(), v.triangle_rgb.end());
          break;
        }
      }
      soup.triangle_link.resize(soup.triangles.size(), std::uint32_t(l));
      soup.triangle_rgb.resize(soup.triangles.size(), v.rgb);
    }
  }
  return soup;
}

Eigen::AlignedBox3d primitive_extent(const Visual& v) {
  const Eigen::Vector3d half = v.shape == Shape::Box        ? Eigen::Vector3d(v.size / 2)
                               : v.shape == Shape::Cylinder ? Eigen::Vector3d(v.size.x(), v.size.x(), v.size.y() / 2)
                                                            : Eigen::Vector3d::Constant(v.size.x());
  return Eigen::AlignedBox3d(-half, half);
}

Eigen::AlignedBox3d visual_bounds(const Visual& v) {
  Eigen::AlignedBox3d box;
  if (v.shape == Shape::Mesh) {
    for (const auto& p : v.vertices) box.extend(v.link_from_visual * p.cast<double>());
    return box;
  }
  const Eigen::AlignedBox3d local = primitive_extent(v);
  for (int i = 0; i < 8; ++i) box.extend(v.link_from_visual * local.corner(Eigen::AlignedBox3d::CornerType(i)));
  return box;
}

Eigen::AlignedBox3d world_bounds(const Scene& scene, const Eigen::Isometry3d& frame_from_world) {
  Eigen::AlignedBox3d box;
  for (const auto& v : tessellate(scene, 8).vertices) box.extend(frame_from_world * v.cast<double>());
  return box;
}

double model_yaw(const Scene& scene) {
  // Directions modulo 90 degrees: the mean of 4 x yaw over the faces, weighted by their area.
  const TriangleSoup soup = tessellate(scene, 8);
  double c = 0, s = 0;
  for (const auto& t : soup.triangles) {
    const Eigen::Vector3d a = soup.vertices[t[0]].cast<double>(), b = soup.vertices[t[1]].cast<double>(),
                          d = soup.vertices[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(d - a);
    const double area = n.norm();
    if (!(area > 0) || n.head<2>().norm() < 0.95 * area) continue;  // vertical faces only
    const double yaw = std::atan2(n.y(), n.x());
    c += area * std::cos(4 * yaw), s += area * std::sin(4 * yaw);
  }
  const double yaw = (c == 0 && s == 0) ? 0.0 : std::atan2(s, c) / 4;
  return std::abs(yaw) < kAlongAxesRad ? 0.0 : yaw;  // an aligned model stays exactly in the world's axes
}

Eigen::Isometry3d world_from_model(const Scene& scene) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(model_yaw(scene), Eigen::Vector3d::UnitZ()));
}

}  // namespace semap::simulate
