#include "urdf_scene.hpp"

#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <console_bridge/console.h>
#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/pointcloud.hpp"
#include "xacro.hpp"

namespace semap::simulate {
namespace fs = std::filesystem;

namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  t.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z).normalized().toRotationMatrix();
  return t;
}

std::uint32_t to_rgb(const urdf::Color& c) {
  auto channel = [](float v) { return std::uint8_t(std::lround(std::clamp(v, 0.f, 1.f) * 255)); };
  return pack_rgb(channel(c.r), channel(c.g), channel(c.b));
}

// The mesh file a URDF names, or why it cannot be found (": package P not found ...", " not found (path)").
std::pair<fs::path, std::string> resolve_mesh(const std::string& name, const fs::path& file) {
  std::string path = name;
  if (path.rfind("file://", 0) == 0) path = path.substr(7);
  if (path.rfind("package://", 0) == 0) {
    // package://pkg/rest: pkg as ROS finds it (ROS_PACKAGE_PATH), else a folder above the file
    const std::string rest = path.substr(10);
    const std::string pkg = rest.substr(0, rest.find('/'));
    const auto found = find_ros_package(pkg, file);
    if (!found) return {fs::path(), ": package " + pkg + " not found on ROS_PACKAGE_PATH or above the file"};
    path = fs::absolute(*found / rest.substr(rest.find('/') + 1))
               .string();  // a ROS_PACKAGE_PATH entry may be relative to the working folder
  }
  const fs::path resolved = fs::path(path).is_absolute() ? fs::path(path) : file.parent_path() / path;
  return {resolved, fs::is_regular_file(resolved) ? "" : " not found (" + resolved.string() + ")"};
}

// The colour a mesh part's material gives it: its diffuse colour, times its diffuse texture's
// mean colour when it has one (a laser scan's camera sees a surface's average, not its grain).
std::optional<std::uint32_t> material_colour(const aiMaterial& material, const fs::path& mesh_file) {
  aiString material_name;
  // assimp's stand-in for a file without materials (an STL, an OBJ without .mtl): no colour given
  if (material.Get(AI_MATKEY_NAME, material_name) == AI_SUCCESS && std::string(material_name.C_Str()) == AI_DEFAULT_MATERIAL_NAME)
    return std::nullopt;
  aiColor4D diffuse(1, 1, 1, 1);
  const bool has_colour = material.Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS;
  cv::Scalar texture(255, 255, 255);
  bool has_texture = false;
  aiString name;
  if (material.GetTexture(aiTextureType_DIFFUSE, 0, &name) == AI_SUCCESS && name.length > 0) {
    std::string texture_path = name.C_Str();
    if (texture_path.rfind("file://", 0) == 0) texture_path = texture_path.substr(7);
    const fs::path path = fs::path(texture_path).is_absolute() ? fs::path(texture_path) : mesh_file.parent_path() / texture_path;
    const cv::Mat image = fs::is_regular_file(path) ? cv::imread(path.string(), cv::IMREAD_COLOR) : cv::Mat();
    if (!image.empty()) texture = cv::mean(image), has_texture = true;  // BGR
  }
  if (!has_colour && !has_texture) return std::nullopt;
  auto channel = [](double v) { return std::uint8_t(std::lround(std::clamp(v, 0.0, 255.0))); };
  return pack_rgb(channel(diffuse.r * texture[2]), channel(diffuse.g * texture[1]), channel(diffuse.b * texture[0]));
}

// A mesh as ROS tools read it (geometric_shapes, RViz): Collada stays as authored, Z up, whatever
// its <up_axis> says (assimp would turn a Z_UP file 90 degrees about x to its own Y up); its
// <unit> is honoured; each part keeps its material's colour unless the URDF gives one.
// False when the mesh file does not exist and `skip_missing` says to leave its visual out.
bool load_mesh(Visual& visual, const urdf::Mesh& mesh, const fs::path& file, const std::string& link, bool urdf_colour,
               bool skip_missing) {
  const auto [path, missing] = resolve_mesh(mesh.filename, file);
  if (!missing.empty()) {
    if (skip_missing) return false;
    throw InputError(file.string(), "link " + link + ": mesh " + mesh.filename + missing +
                                        " (simulate.skip_missing_meshes = true leaves such visuals out)");
  }
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices);
  if (!scene || !scene->mRootNode) throw InputError(path.string(), std::string("cannot read mesh: ") + importer.GetErrorString());
  const Eigen::Vector3f scale(float(mesh.scale.x), float(mesh.scale.y), float(mesh.scale.z));
  std::vector<std::optional<std::uint32_t>> colours(scene->mNumMaterials);
  for (unsigned m = 0; m < scene->mNumMaterials; ++m) colours[m] = material_colour(*scene->mMaterials[m], path);
  bool coloured = false;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* part = scene->mMeshes[m];
    const int base = int(visual.vertices.size());
    for (unsigned v = 0; v < part->mNumVertices; ++v)
      visual.vertices.emplace_back(part->mVertices[v].x * scale.x(), part->mVertices[v].y * scale.y(), part->mVertices[v].z * scale.z());
    const auto colour = part->mMaterialIndex < colours.size() ? colours[part->mMaterialIndex] : std::nullopt;
    coloured = coloured || colour.has_value();
    for (unsigned f = 0; f < part->mNumFaces; ++f) {
      if (part->mFaces[f].mNumIndices != 3) continue;
      const unsigned* i = part->mFaces[f].mIndices;
      visual.triangles.emplace_back(base + int(i[0]), base + int(i[1]), base + int(i[2]));
      visual.triangle_rgb.push_back(colour.value_or(visual.rgb));
    }
  }
  if (visual.triangles.empty()) throw InputError(path.string(), "mesh has no triangles");
  if (urdf_colour || !coloured) {
    visual.triangle_rgb.clear();
    return true;
  }
  // One colour for whatever reads a visual's colour alone: its triangles' mean.
  double sum[3] = {0, 0, 0};
  for (const std::uint32_t c : visual.triangle_rgb) sum[0] += (c >> 16) & 255, sum[1] += (c >> 8) & 255, sum[2] += c & 255;
  const double n = double(visual.triangle_rgb.size());
  visual.rgb = pack_rgb(std::uint8_t(std::lround(sum[0] / n)), std::uint8_t(std::lround(sum[1] / n)), std::uint8_t(std::lround(sum[2] / n)));
  return true;
}

// A shape's lengths must be positive and finite: a NaN, zero or negative box is no part of a
// kitchen, and left in it would leave the part out of the truth or turn it inside out.
void check_lengths(const fs::path& file, const std::string& link, const std::string& what, std::initializer_list<double> lengths) {
  for (double v : lengths)
    if (!(std::isfinite(v) && v > 0)) {
      std::string given;
      for (double w : lengths) given += (given.empty() ? "" : " ") + std::to_string(w);
      throw InputError(file.string(), "link " + link + ": " + what + " (" + given + ") must be positive finite lengths");
    }
}

void check_finite(const fs::path& file, const std::string& what, const Eigen::Isometry3d& pose) {
  if (!pose.matrix().allFinite()) throw InputError(file.string(), what + ": its origin (xyz, rpy) is not finite");
}

bool looks_like_xacro(const std::string& text) {
  return text.find("<macro") != std::string::npos || text.find("<xacro:") != std::string::npos ||
         text.find("<include") != std::string::npos || text.find("${") != std::string::npos ||
         text.find("$(") != std::string::npos;
}

}  // namespace

Scene scene_from_urdf(const std::string& text, const fs::path& file, bool skip_missing_meshes,
                      std::vector<SkippedVisual>* skipped, std::vector<std::string>* warnings) {
  // urdfdom reports its parse errors through console_bridge, and drops a <visual> it cannot
  // read (a size of "nan") with an error but no failure: any error it reports is the scene's.
  struct FirstError : console_bridge::OutputHandler {
    std::string text;
    void log(const std::string& message, console_bridge::LogLevel level, const char*, int) override {
      if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && text.empty()) text = message;
    }
  } first_error;
  console_bridge::useOutputHandler(&first_error);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  console_bridge::restorePreviousOutputHandler();
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  if (!model) throw InputError(file.string(), "not a valid URDF (urdfdom could not parse it: a cycle, a missing link or bad XML)");
  if (!first_error.text.empty()) throw InputError(file.string(), "urdfdom: " + one_line(first_error.text));
  Scene scene;
  scene.name = model->getName();
  std::map<std::string, int> index;
  std::vector<std::string> names;
  for (const auto& [name, link] : model->links_) names.push_back(name);  // sorted by the map: deterministic
  for (const auto& name : names) {
    index[name] = int(scene.links.size());
    Link link;
    link.name = name;
    for (const auto& v : model->links_.at(name)->visual_array) {
      if (!v || !v->geometry) continue;
      Visual visual;
      visual.link_from_visual = to_isometry(v->origin);
      check_finite(file, "link " + name + "'s visual", visual.link_from_visual);
      bool urdf_colour = true;
      if (v->material) visual.rgb = to_rgb(v->material->color);
      else if (const auto m = model->getMaterial(v->material_name)) visual.rgb = to_rgb(m->color);
      else urdf_colour = false;
      switch (v->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& box = dynamic_cast<const urdf::Box&>(*v->geometry);
          visual.shape = Shape::Box;
          visual.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
          check_lengths(file, name, "box size", {box.dim.x, box.dim.y, box.dim.z});
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& c = dynamic_cast<const urdf::Cylinder&>(*v->geometry);
          visual.shape = Shape::Cylinder;
          visual.size = Eigen::Vector3d(c.radius, c.length, 0);
          check_lengths(file, name, "cylinder radius and length", {c.radius, c.length});
          break;
        }
        case urdf::Geometry::SPHERE:
          visual.shape = Shape::Sphere;
          visual.size = Eigen::Vector3d(dynamic_cast<const urdf::Sphere&>(*v->geometry).radius, 0, 0);
          check_lengths(file, name, "sphere radius", {visual.size.x()});
          break;
        case urdf::Geometry::MESH:
          visual.shape = Shape::Mesh;
          if (!load_mesh(visual, dynamic_cast<const urdf::Mesh&>(*v->geometry), file, name, urdf_colour,
                         skip_missing_meshes)) {
            if (skipped) skipped->push_back({name, dynamic_cast<const urdf::Mesh&>(*v->geometry).filename});
            continue;
          }
          break;
      }
      link.visuals.push_back(std::move(visual));
    }
    scene.links.push_back(std::move(link));
  }
  std::vector<std::string> joint_names;
  for (const auto& [name, joint] : model->joints_) joint_names.push_back(name);
  for (const auto& name : joint_names) {
    const auto& j = *model->joints_.at(name);
    Joint joint;
    joint.name = name;
    switch (j.type) {
      case urdf::Joint::FIXED: joint.type = JointType::Fixed; break;
      case urdf::Joint::PRISMATIC: joint.type = JointType::Prismatic; break;
      case urdf::Joint::REVOLUTE: joint.type = JointType::Revolute; break;
      case urdf::Joint::CONTINUOUS: joint.type = JointType::Continuous; break;
      case urdf::Joint::FLOATING:
      case urdf::Joint::PLANAR:
        // A scene is scanned in one configuration: the child stands at the joint's origin, as a
        // model with no joint state is shown, and is no articulated part.
        joint.type = JointType::Fixed;
        if (warnings)
          warnings->push_back(file.string() + ": joint " + name + " is " +
                              (j.type == urdf::Joint::FLOATING ? "floating" : "planar") +
                              ": its child stands at the joint's origin and is not articulated");
        break;
      default:
        throw InputError(file.string(), "joint " + name + " has no known type");
    }
    if (!index.count(j.parent_link_name) || !index.count(j.child_link_name))
      throw InputError(file.string(), "joint " + name + " names a link that does not exist");
    joint.parent = index[j.parent_link_name];
    joint.child = index[j.child_link_name];
    joint.parent_from_joint = to_isometry(j.parent_to_joint_origin_transform);
    joint.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
    check_finite(file, "joint " + name, joint.parent_from_joint);
    if (!joint.axis.allFinite()) throw InputError(file.string(), "joint " + name + " has an axis that is not finite");
    if (joint.type != JointType::Fixed && joint.axis.norm() < 1e-9) throw InputError(file.string(), "joint " + name + " has a zero axis");
    if (j.limits) {
      joint.lower = j.limits->lower;
      joint.upper = j.limits->upper;
      const bool limited = joint.type == JointType::Prismatic || joint.type == JointType::Revolute;
      if (limited && !(std::isfinite(joint.lower) && std::isfinite(joint.upper)))
        throw InputError(file.string(), "joint " + name + ": its limits are not finite");
      if (limited && joint.lower > joint.upper)
        throw InputError(file.string(), "joint " + name + ": its lower limit " + std::to_string(joint.lower) + " is above its upper limit " +
                                            std::to_string(joint.upper));
    }
    if (joint.type == JointType::Continuous) {
      joint.lower = 0;
      joint.upper = 2 * M_PI;
    }
    if (scene.links[joint.child].parent_joint >= 0) throw InputError(file.string(), "link " + j.child_link_name + " has two parent joints");
    scene.links[joint.child].parent_joint = int(scene.joints.size());
    scene.joints.push_back(joint);
  }
  try {
    scene.root();
    scene.world_from_link();
  } catch (const InternalError& e) {
    throw InputError(file.string(), e.what());
  }
  return scene;
}

UrdfScene load_urdf_scene(const fs::path& file, bool skip_missing_meshes) {
  UrdfScene out;
  const std::string text = read_file(file);
  if (looks_like_xacro(text)) {
    auto expanded = expand_xacro(file);
    out.urdf = std::move(expanded.urdf);
    out.warnings = std::move(expanded.warnings);
  } else {
    out.urdf = text;
  }
  out.scene = scene_from_urdf(out.urdf, file, skip_missing_meshes, &out.skipped, &out.warnings);
  classify(out.scene);
  return out;
}

namespace {

std::string origin_xml(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.rotation();
  const double roll = std::atan2(r(2, 1), r(2, 2)), pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0)),
               yaw = std::atan2(r(1, 0), r(0, 0));
  return fmt::format("<origin xyz=\"{:.9g} {:.9g} {:.9g}\" rpy=\"{:.9g} {:.9g} {:.9g}\"/>", t.translation().x(),
                     t.translation().y(), t.translation().z(), roll, pitch, yaw);
}

}  // namespace

namespace {

std::string obj_text(const Visual& mesh) {
  std::string out;
  for (const auto& v : mesh.vertices) out += fmt::format("v {:.9g} {:.9g} {:.9g}\n", v.x(), v.y(), v.z());
  for (const auto& t : mesh.triangles) out += fmt::format("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
  return out;
}

}  // namespace

std::string scene_to_urdf(const Scene& scene, std::vector<std::pair<std::string, std::string>>* mesh_files) {
  std::string out = "<?xml version=\"1.0\"?>\n<robot name=\"" + scene.name + "\">\n";
  for (const Link& link : scene.links) {
    out += "  <link name=\"" + link.name + "\">\n";
    for (std::size_t k = 0; k < link.visuals.size(); ++k) {
      const Visual& v = link.visuals[k];
      std::string geometry;
      switch (v.shape) {
        case Shape::Box:
          geometry = fmt::format("<box size=\"{:.9g} {:.9g} {:.9g}\"/>", v.size.x(), v.size.y(), v.size.z());
          break;
        case Shape::Cylinder:
          geometry = fmt::format("<cylinder radius=\"{:.9g}\" length=\"{:.9g}\"/>", v.size.x(), v.size.y());
          break;
        case Shape::Sphere:
          geometry = fmt::format("<sphere radius=\"{:.9g}\"/>", v.size.x());
          break;
        case Shape::Mesh: {
          if (!mesh_files) throw InternalError("scene_to_urdf: link " + link.name + " has a mesh visual and nowhere to write it");
          const std::string file = "meshes/" + link.name + "_" + std::to_string(k) + ".obj";
          mesh_files->emplace_back(file, obj_text(v));
          geometry = "<mesh filename=\"" + file + "\"/>";
          break;
        }
      }
      out += fmt::format(
          "    <visual>{}<geometry>{}</geometry><material name=\"{}_{}\"><color rgba=\"{:.6g} {:.6g} {:.6g} "
          "1\"/></material></visual>\n",
          origin_xml(v.link_from_visual), geometry, link.name, k, ((v.rgb >> 16) & 255) / 255.0,
          ((v.rgb >> 8) & 255) / 255.0, (v.rgb & 255) / 255.0);
    }
    out += "  </link>\n";
  }
  static const char* kTypes[] = {"fixed", "prismatic", "revolute", "continuous"};
  for (const Joint& j : scene.joints) {
    out += fmt::format("  <joint name=\"{}\" type=\"{}\"><parent link=\"{}\"/><child link=\"{}\"/>{}", j.name,
                       kTypes[int(j.type)], scene.links[std::size_t(j.parent)].name,
                       scene.links[std::size_t(j.child)].name, origin_xml(j.parent_from_joint));
    if (j.type != JointType::Fixed)
      out += fmt::format("<axis xyz=\"{:.9g} {:.9g} {:.9g}\"/>", j.axis.x(), j.axis.y(), j.axis.z());
    if (j.type == JointType::Prismatic || j.type == JointType::Revolute)
      out += fmt::format("<limit lower=\"{:.9g}\" upper=\"{:.9g}\" effort=\"1\" velocity=\"1\"/>", j.lower, j.upper);
    out += "</joint>\n";
  }
  return out + "</robot>\n";
}

void open_joints(Scene& scene, const std::string& assignments) {
  std::stringstream list(assignments);
  for (std::string item; std::getline(list, item, ',');) {
    if (item.find_first_not_of(" ") == std::string::npos) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw InputError("simulate.open", "'" + item + "' is not joint=value");
    std::string name = item.substr(0, eq);
    name.erase(0, name.find_first_not_of(' '));
    name.erase(name.find_last_not_of(' ') + 1);
    double value = 0;
    try {
      value = std::stod(item.substr(eq + 1));
    } catch (const std::exception&) {
      throw InputError("simulate.open", "'" + item + "' has no number after '='");
    }
    try {
      scene.set_joint_value(name, value);
    } catch (const InputError& e) {
      throw InputError("simulate.open", e.problem());
    }
  }
}

}  // namespace semap::simulate
