#pragma once
// URDF scenes: links with box, cylinder, sphere and mesh visuals (meshes through assimp),
// fixed, prismatic, revolute and continuous joints, material colours. A file ending in
// .xacro or holding xacro macros (the IAS kitchen's .urdf.xml) is expanded first.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "scene.hpp"

namespace semap::simulate {

// A mesh visual left out because its file does not exist (when the user asked to skip them).
struct SkippedVisual {
  std::string link, mesh;
};

struct UrdfScene {
  Scene scene;
  std::string urdf;                   // the (expanded) URDF text
  std::vector<std::string> warnings;
  std::vector<SkippedVisual> skipped;
};

// Throws InputError naming the file: malformed XML or URDF, cycles, missing meshes (unless
// `skip_missing_meshes`: then they are listed). A floating or planar joint holds its child at
// the joint's origin, as a fixed one (`warnings` says so).
UrdfScene load_urdf_scene(const std::filesystem::path& file, bool skip_missing_meshes = false);
Scene scene_from_urdf(const std::string& urdf, const std::filesystem::path& file, bool skip_missing_meshes = false,
                      std::vector<SkippedVisual>* skipped = nullptr, std::vector<std::string>* warnings = nullptr);

// The scene as URDF text (boxes, cylinders, spheres and meshes with their colours; joints with
// their origins, axes and limits): a generated kitchen through the URDF path types as any lab's
// model does. Mesh visuals are named meshes/LINK_K.obj, relative to the URDF, and their OBJ text
// added to `mesh_files` (path, text); InternalError for a mesh without it.
std::string scene_to_urdf(const Scene& scene, std::vector<std::pair<std::string, std::string>>* mesh_files = nullptr);

// Types links from the model's structure, not from their names: children of prismatic joints
// are drawers, of revolute and continuous joints doors; elongated boxes fixed to a front are
// handles, small cylinders on a front are knobs; tall thin boxes are walls; large flat boxes
// at the bottom and top are floor and ceiling; flat boxes at counter height over a cupboard
// are counter tops, over open floor tables; other flat boards are shelves.
void classify(Scene& scene);

// Adds floor, ceiling and four walls around a scene that lacks them (URDF models of furniture
// only), `margin` beyond the furniture, so that the simulated robot has a room to stand in.
void enclose_in_room(Scene& scene, double margin, double height);

// Joint values from "name=value,name=value" (m or rad); InputError for an unknown joint.
void open_joints(Scene& scene, const std::string& assignments);

}  // namespace semap::simulate
