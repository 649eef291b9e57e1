// URDF scenes and the old-style xacro of the IAS kitchen: expressions, macros and includes,
// every geometry and joint type, structure-based object types, and errors naming the file.
#include "urdf_scene.hpp"

#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <map>

#include "kitchen.hpp"
#include "poses.hpp"
#include "raycaster.hpp"
#include "semap/common/error.hpp"
#include "semap/common/geometry.hpp"
#include "test_support.hpp"
#include "truth.hpp"
#include "xacro.hpp"

namespace semap::simulate {
namespace {
namespace fs = std::filesystem;

const char* kIasModel =
    "christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/kitchen_model/ias_kitchen_defs/kitchen/ias_kitchen.urdf.xml";

TEST(Xacro, ExpressionsFollowArithmeticAndTolerateTheStrayParenthesis) {
  const std::map<std::string, std::string> scope = {{"a", "2"}, {"b", "0.5"}, {"rpy", "0 0 1.57"}};
  int unbalanced = 0;
  EXPECT_EQ(evaluate_expression("a+b*4", scope, unbalanced), "4");
  EXPECT_EQ(evaluate_expression("-(a - 3) / b", scope, unbalanced), "2");
  EXPECT_EQ(evaluate_expression("a * (b + 1) / 12", scope, unbalanced), "0.25");
  EXPECT_EQ(evaluate_expression("rpy", scope, unbalanced), "0 0 1.57");  // a lone name is text
  EXPECT_EQ(unbalanced, 0);
  EXPECT_EQ(evaluate_expression("a * (b + 1) / 12)", scope, unbalanced), "0.25");  // the IAS model's typo
  EXPECT_EQ(unbalanced, 1);
  EXPECT_THROW(evaluate_expression("c + 1", scope, unbalanced), InputError);
  EXPECT_THROW(evaluate_expression("a / (b - 0.5)", scope, unbalanced), InputError);
  EXPECT_THROW(evaluate_expression("a +", scope, unbalanced), InputError);
}

TEST(Xacro, ExpressionsArePythonsOverNumbersTextAndBooleans) {
  const std::map<std::string, std::string> scope = {{"w", "0.6"}, {"side", "left"}, {"flag", "true"}, {"n", "3"}};
  int unbalanced = 0;
  EXPECT_EQ(evaluate_expression("w/2 if side == 'left' else -w/2", scope, unbalanced), "0.3");
  EXPECT_EQ(evaluate_expression("w/2 if side == 'right' else -w/2", scope, unbalanced), "-0.3");
  EXPECT_EQ(evaluate_expression("-2**2", scope, unbalanced), "-4");  // ** binds tighter than the sign
  EXPECT_EQ(evaluate_expression("7 // 2 + 7 % 2", scope, unbalanced), "4");
  EXPECT_EQ(evaluate_expression("radians(180) == pi", scope, unbalanced), "True");
  EXPECT_EQ(evaluate_expression("math.cos(0) + max(1, n)", scope, unbalanced), "4");
  EXPECT_EQ(evaluate_expression("flag and n > 2", scope, unbalanced), "True");
  EXPECT_EQ(evaluate_expression("not flag or 0 < n < 2", scope, unbalanced), "False");
  EXPECT_EQ(evaluate_expression("side + '_door'", scope, unbalanced), "left_door");
  EXPECT_THROW(evaluate_expression("side * 2", scope, unbalanced), InputError);
  EXPECT_THROW(evaluate_expression("w if n", scope, unbalanced), InputError);
  EXPECT_THROW(evaluate_expression("nosuch(1)", scope, unbalanced), InputError);
  EXPECT_EQ(xacro_condition("True"), std::optional<bool>(true));
  EXPECT_EQ(xacro_condition("0"), std::optional<bool>(false));
  EXPECT_EQ(xacro_condition("maybe"), std::nullopt);
}

class UrdfTest : public testing::TempDirTest {};

TEST_F(UrdfTest, MacrosIncludesAndPropertiesExpand) {
  testing::write_text(dir / "pkg/defs/parts.xml",
                      "<robot><property name=\"w\" value=\"0.4\"/>"
                      "<macro name=\"board\" params=\"parent name z\"><joint name=\"${name}_j\" type=\"fixed\"><parent link=\"${parent}\"/>"
                      "<child link=\"${name}\"/><origin xyz=\"0 0 ${z + w/2}\"/></joint><link name=\"${name}\"><visual><geometry>"
                      "<box size=\"${w} ${w*2} 0.02\"/></geometry></visual></link></macro></robot>");
  testing::write_text(dir / "pkg/scene.urdf.xml",
                      "<robot name=\"s\"><include filename=\"$(find pkg)/defs/parts.xml\"/><link name=\"root\"/>"
                      "<board parent=\"root\" name=\"b1\" z=\"${1 - 0.1}\"/></robot>");
  const auto result = expand_xacro(dir / "pkg/scene.urdf.xml");
  const Scene scene = scene_from_urdf(result.urdf, dir / "pkg/scene.urdf.xml");
  ASSERT_EQ(scene.links.size(), 2u);
  const int b1 = scene.find_link("b1");
  ASSERT_GE(b1, 0);
  EXPECT_NEAR(scene.world_from_link()[b1].translation().z(), 1.1, 1e-12);
  EXPECT_NEAR(scene.links[b1].visuals[0].size.y(), 0.8, 1e-12);
}

// A cabinet written as ROS 2 models write xacro: args with defaults, macro parameters with
// defaults and from the caller, an origin block and a content block, conditionals, a property
// inside a macro, includes with $(dirname). The expansion is what xacro makes of it.
TEST_F(UrdfTest, NewStyleXacroExpandsAsXacroDoes) {
  testing::write_text(
      dir / "parts/cabinet.xacro",
      "<robot xmlns:xacro=\"http://ros.org/wiki/xacro\">"
      "<xacro:macro name=\"front\" params=\"name parent hinge:=left w:=^ *origin **visuals\">"
      "<xacro:property name=\"half\" value=\"${w/2}\"/>"
      "<joint name=\"${name}_joint\" type=\"revolute\"><parent link=\"${parent}\"/><child link=\"${name}\"/>"
      "<xacro:insert_block name=\"origin\"/><axis xyz=\"0 0 ${1 if hinge == 'left' else -1}\"/>"
      "<limit lower=\"0\" upper=\"${pi/2}\" effort=\"1\" velocity=\"1\"/></joint>"
      "<link name=\"${name}\"><visual><origin xyz=\"0 ${half if hinge == 'left' else -half} 0\"/>"
      "<geometry><box size=\"0.02 ${w} 0.7\"/></geometry></visual><xacro:insert_block name=\"visuals\"/></link>"
      "</xacro:macro></robot>");
  testing::write_text(
      dir / "kitchen.urdf.xacro",
      "<robot name=\"k\" xmlns:xacro=\"http://ros.org/wiki/xacro\">"
      "<xacro:arg name=\"with_second\" default=\"true\"/><xacro:arg name=\"height\" default=\"0.1\"/>"
      "<xacro:include filename=\"$(dirname)/parts/cabinet.xacro\"/>"
      "<xacro:property name=\"w\" value=\"0.5\"/><xacro:property name=\"z\" value=\"$(arg height)\"/>"
      "<xacro:property name=\"w\" default=\"9\"/>"  // a default does not replace a value
      "<link name=\"body\"/>"
      "<xacro:front name=\"door_a\" parent=\"body\"><origin xyz=\"0.3 0 ${z + 0.35}\"/>"
      "<bundle><visual><geometry><sphere radius=\"0.01\"/></geometry></visual></bundle></xacro:front>"
      "<xacro:if value=\"$(arg with_second)\">"
      "<xacro:front name=\"door_b\" parent=\"body\" hinge=\"right\" w=\"0.4\"><origin xyz=\"0.3 1 ${z + 0.35}\"/>"
      "<bundle/></xacro:front></xacro:if>"
      "<xacro:unless value=\"$(arg with_second)\"><link name=\"never\"/></xacro:unless>"
      "</robot>");
  const UrdfScene loaded = load_urdf_scene(dir / "kitchen.urdf.xacro");
  const Scene& scene = loaded.scene;
  ASSERT_EQ(scene.links.size(), 3u);
  EXPECT_LT(scene.find_link("never"), 0);
  const int a = scene.find_link("door_a"), b = scene.find_link("door_b");
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  // w from the caller (0.5) for door_a, given (0.4) for door_b; the hinge's side flips the axis
  // and which way the board hangs off it.
  ASSERT_EQ(scene.links[a].visuals.size(), 2u);  // the content block's sphere too
  ASSERT_EQ(scene.links[b].visuals.size(), 1u);
  EXPECT_NEAR(scene.links[a].visuals[0].size.y(), 0.5, 1e-12);
  EXPECT_NEAR(scene.links[b].visuals[0].size.y(), 0.4, 1e-12);
  EXPECT_NEAR(scene.links[a].visuals[0].link_from_visual.translation().y(), 0.25, 1e-12);
  EXPECT_NEAR(scene.links[b].visuals[0].link_from_visual.translation().y(), -0.2, 1e-12);
  const Joint& ja = scene.joints[std::size_t(scene.links[a].parent_joint)];
  const Joint& jb = scene.joints[std::size_t(scene.links[b].parent_joint)];
  EXPECT_NEAR(ja.axis.z(), 1, 1e-12);
  EXPECT_NEAR(jb.axis.z(), -1, 1e-12);
  EXPECT_NEAR(ja.upper, M_PI / 2, 1e-9);
  EXPECT_NEAR(scene.world_from_link()[b].translation().z(), 0.45, 1e-12);  // the arg's default
  EXPECT_TRUE(loaded.warnings.empty());
}

TEST_F(UrdfTest, XacroMistakesAreInputErrorsThatSayWhat) {
  auto problem = [&](const std::string& body) {
    testing::write_text(dir / "m.urdf.xacro",
                        "<robot name=\"m\" xmlns:xacro=\"http://ros.org/wiki/xacro\">" + body + "</robot>");
    try {
      load_urdf_scene(dir / "m.urdf.xacro");
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir / "m.urdf.xacro").string());
      return e.problem();
    }
    return std::string("no error");
  };
  EXPECT_NE(problem("<link name=\"$(arg nope)\"/>").find("$(arg nope)"), std::string::npos);
  EXPECT_NE(problem("<xacro:if value=\"perhaps\"><link name=\"a\"/></xacro:if>").find("neither true nor false"),
            std::string::npos);
  EXPECT_NE(problem("<xacro:macro name=\"m\" params=\"*origin\"><link name=\"a\"/></xacro:macro><xacro:m/>")
                .find("needs a block"),
            std::string::npos);
  EXPECT_NE(problem("<xacro:macro name=\"m\" params=\"\"><xacro:insert_block name=\"x\"/></xacro:macro><xacro:m/>")
                .find("no such block"),
            std::string::npos);
  EXPECT_NE(problem("<xacro:macro name=\"m\" params=\"p\"><link name=\"${p}\"/></xacro:macro><xacro:m/>")
                .find("needs parameter p"),
            std::string::npos);
  EXPECT_NE(problem("<link name=\"$(eval 1+1)\"/>").find("$(eval 1+1)"), std::string::npos);
}

TEST_F(UrdfTest, EveryGeometryAndJointTypeAndColour) {
  testing::write_text(dir / "cube.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
  testing::write_text(dir / "s.urdf",
                      "<robot name=\"s\"><material name=\"red\"><color rgba=\"1 0 0 1\"/></material>"
                      "<link name=\"base\"><visual><geometry><box size=\"1 1 1\"/></geometry><material name=\"red\"/></visual></link>"
                      "<link name=\"slide\"><visual><geometry><cylinder radius=\"0.1\" length=\"0.5\"/></geometry></visual></link>"
                      "<link name=\"hinge\"><visual><geometry><sphere radius=\"0.2\"/></geometry></visual></link>"
                      "<link name=\"wheel\"><visual><geometry><mesh filename=\"cube.obj\" scale=\"2 2 2\"/></geometry></visual></link>"
                      "<joint name=\"p\" type=\"prismatic\"><parent link=\"base\"/><child link=\"slide\"/><axis xyz=\"1 0 0\"/>"
                      "<limit lower=\"0\" upper=\"0.4\" effort=\"1\" velocity=\"1\"/></joint>"
                      "<joint name=\"r\" type=\"revolute\"><parent link=\"base\"/><child link=\"hinge\"/><origin xyz=\"0 1 0\"/>"
                      "<axis xyz=\"0 0 1\"/><limit lower=\"0\" upper=\"1.5\" effort=\"1\" velocity=\"1\"/></joint>"
                      "<joint name=\"c\" type=\"continuous\"><parent link=\"hinge\"/><child link=\"wheel\"/><axis xyz=\"0 1 0\"/></joint>"
                      "</robot>");
  UrdfScene loaded = load_urdf_scene(dir / "s.urdf");
  Scene& scene = loaded.scene;
  ASSERT_EQ(scene.links.size(), 4u);
  EXPECT_EQ(scene.links[scene.find_link("base")].visuals[0].rgb, 0xFF0000u);
  EXPECT_EQ(scene.links[scene.find_link("wheel")].visuals[0].triangles.size(), 4u);
  EXPECT_EQ(scene.links[scene.find_link("slide")].type, ObjectType::Drawer);
  EXPECT_EQ(scene.links[scene.find_link("hinge")].type,
            ObjectType::Unknown);  // a sphere turning about its centre is no door
  open_joints(scene, "p=0.3, r=0.5");
  const auto poses = scene.world_from_link();
  EXPECT_NEAR(poses[scene.find_link("slide")].translation().x(), 0.3, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(poses[scene.find_link("hinge")].linear()).angle(), 0.5, 1e-12);
  EXPECT_THROW(open_joints(scene, "nope=1"), InputError);
  // The mesh is really there for the ray caster: a ray into the scaled tetrahedron hits it.
  const RayCaster caster(scene);
  Hit hit;
  EXPECT_TRUE(caster.cast({0.2f, 1.2f, 5.f}, {0, 0, -1}, 0, 10, hit));
}

// A box 0.4 x 0.2 x 0.1 m standing on z = 0, as Collada (with its up axis and one material) and
// as OBJ: the same vertices in every file.
struct MeshBox {
  std::vector<Eigen::Vector3d> corners;
  std::vector<Eigen::Vector3i> faces;
  MeshBox() {
    for (int i = 0; i < 8; ++i) corners.emplace_back(i & 1 ? 0.2 : -0.2, i & 2 ? 0.1 : -0.1, i & 4 ? 0.1 : 0.0);
    faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  }
  std::string collada(const std::string& up_axis, const std::string& rgba) const {
    std::string positions, indices;
    for (const auto& c : corners) positions += std::to_string(c.x()) + " " + std::to_string(c.y()) + " " + std::to_string(c.z()) + " ";
    for (const auto& f : faces) indices += std::to_string(f.x()) + " " + std::to_string(f.y()) + " " + std::to_string(f.z()) + " ";
    return "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">"
           "<asset><unit name=\"meter\" meter=\"1\"/><up_axis>" + up_axis + "</up_axis></asset>"
           "<library_effects><effect id=\"fx\"><profile_COMMON><technique sid=\"common\"><lambert><diffuse><color>" + rgba +
           "</color></diffuse></lambert></technique></profile_COMMON></effect></library_effects>"
           "<library_materials><material id=\"paint\" name=\"paint\"><instance_effect url=\"#fx\"/></material></library_materials>"
           "<library_geometries><geometry id=\"box\"><mesh><source id=\"pos\"><float_array id=\"pos-a\" count=\"24\">" + positions +
           "</float_array><technique_common><accessor source=\"#pos-a\" count=\"8\" stride=\"3\"><param name=\"X\" type=\"float\"/>"
           "<param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/></accessor></technique_common></source>"
           "<vertices id=\"vtx\"><input semantic=\"POSITION\" source=\"#pos\"/></vertices><triangles material=\"paint\" count=\"12\">"
           "<input semantic=\"VERTEX\" source=\"#vtx\" offset=\"0\"/><p>" + indices + "</p></triangles></mesh></geometry></library_geometries>"
           "<library_visual_scenes><visual_scene id=\"scene\"><node id=\"n\"><instance_geometry url=\"#box\"><bind_material><technique_common>"
           "<instance_material symbol=\"paint\" target=\"#paint\"/></technique_common></bind_material></instance_geometry></node></visual_scene>"
           "</library_visual_scenes><scene><instance_visual_scene url=\"#scene\"/></scene></COLLADA>\n";
  }
  std::string obj() const {
    std::string out;
    for (const auto& c : corners) out += "v " + std::to_string(c.x()) + " " + std::to_string(c.y()) + " " + std::to_string(c.z()) + "\n";
    for (const auto& f : faces) out += "f " + std::to_string(f.x() + 1) + " " + std::to_string(f.y() + 1) + " " + std::to_string(f.z() + 1) + "\n";
    return out;
  }
};

TEST_F(UrdfTest, ColladaStaysAsAuthoredWhateverItsUpAxisAndKeepsItsMaterialsColour) {
  const MeshBox box;
  testing::write_text(dir / "z_up.dae", box.collada("Z_UP", "1 0 0 1"));
  testing::write_text(dir / "y_up.dae", box.collada("Y_UP", "1 0 0 1"));
  testing::write_text(dir / "box.obj", box.obj());
  auto load = [&](const std::string& mesh, const std::string& material) {
    testing::write_text(dir / "m.urdf", "<robot name=\"m\"><material name=\"blue\"><color rgba=\"0 0 1 1\"/></material><link name=\"part\"><visual>"
                                        "<geometry><mesh filename=\"" + mesh + "\"/></geometry>" + material + "</visual></link></robot>");
    return load_urdf_scene(dir / "m.urdf").scene.links.at(0).visuals.at(0);
  };
  for (const char* mesh : {"z_up.dae", "y_up.dae", "box.obj"}) {
    SCOPED_TRACE(mesh);
    const Eigen::AlignedBox3d bounds = visual_bounds(load(mesh, ""));
    EXPECT_TRUE(bounds.min().isApprox(Eigen::Vector3d(-0.2, -0.1, 0.0), 1e-6)) << bounds.min().transpose();
    EXPECT_TRUE(bounds.max().isApprox(Eigen::Vector3d(0.2, 0.1, 0.1), 1e-6)) << bounds.max().transpose();
  }
  // The mesh's own colour when the URDF gives none, for every triangle the camera sees; the URDF's wins.
  const Visual red = load("z_up.dae", "");
  EXPECT_EQ(red.rgb, 0xFF0000u);
  ASSERT_EQ(red.triangle_rgb.size(), red.triangles.size());
  for (const auto c : red.triangle_rgb) EXPECT_EQ(c, 0xFF0000u);
  const Visual blue = load("z_up.dae", "<material name=\"blue\"/>");
  EXPECT_EQ(blue.rgb, 0x0000FFu);
  EXPECT_TRUE(blue.triangle_rgb.empty());
  EXPECT_EQ(load("box.obj", "").rgb, 0x808080u) << "an OBJ without materials stays the default grey";
}

// The IAI apartment (another lab's model) gives most links a Collada visual (Z_UP) and an OBJ
// collision copy, with the copy's own origin where it was exported otherwise (the tap's OBJ is
// Y up: rpy 1.5708 0 0). Each visual must lie where its collision copy does, in the link's frame.
TEST_F(UrdfTest, TheApartmentsColladaVisualsLieWhereTheirObjCollisionCopiesDo) {
  const fs::path urdf = testing::mirror_file("code-iai/iai_maps/4d00cf3adcb89767d5992039af4b3a1afaf808f2/iai_apartment/urdf/apartment.urdf");
  if (urdf.empty()) GTEST_SKIP() << "real-data mirror not found";
  const fs::path package = urdf.parent_path().parent_path();
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.LoadFile(urdf.c_str()), tinyxml2::XML_SUCCESS);
  // The part's bounds in its link's frame: `element` (visual or collision) with its origin.
  auto bounds = [&](const tinyxml2::XMLElement* element) {
    const auto* mesh = element->FirstChildElement("geometry")->FirstChildElement("mesh");
    std::string file = mesh->Attribute("filename");
    file = (package / file.substr(file.find('/', 10) + 1)).string();  // package://iai_apartment/...
    std::string origin;
    if (const auto* o = element->FirstChildElement("origin"))
      origin = std::string("<origin xyz=\"") + (o->Attribute("xyz") ? o->Attribute("xyz") : "0 0 0") + "\" rpy=\"" +
               (o->Attribute("rpy") ? o->Attribute("rpy") : "0 0 0") + "\"/>";
    testing::write_text(dir / "m.urdf", "<robot name=\"m\"><link name=\"part\"><visual>" + origin + "<geometry><mesh filename=\"" + file +
                                        "\"/></geometry></visual></link></robot>");
    return visual_bounds(load_urdf_scene(dir / "m.urdf").scene.links.at(0).visuals.at(0));
  };
  auto mesh_of = [](const tinyxml2::XMLElement* element) -> std::string {
    const auto* g = element ? element->FirstChildElement("geometry") : nullptr;
    const auto* m = g ? g->FirstChildElement("mesh") : nullptr;
    return m && m->Attribute("filename") ? m->Attribute("filename") : "";
  };
  std::size_t pairs = 0;
  for (const auto* link = doc.RootElement()->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
    const auto* visual = link->FirstChildElement("visual");
    const auto* collision = link->FirstChildElement("collision");
    const std::string dae = mesh_of(visual), obj = mesh_of(collision);
    if (dae.size() < 4 || obj.size() < 4 || dae.substr(dae.size() - 4) != ".dae" || obj != dae.substr(0, dae.size() - 4) + ".obj") continue;
    if (!fs::exists(package / dae.substr(dae.find('/', 10) + 1))) continue;  // the two meshes the snapshot lacks
    SCOPED_TRACE(link->Attribute("name"));
    const auto seen = bounds(visual), copy = bounds(collision);
    // 1 cm: the two exports differ by a few millimetres; a turn by 90 degrees moves decimetres
    EXPECT_LT((seen.min() - copy.min()).norm(), 0.01) << seen.min().transpose() << " / " << copy.min().transpose();
    EXPECT_LT((seen.max() - copy.max()).norm(), 0.01) << seen.max().transpose() << " / " << copy.max().transpose();
    ++pairs;
  }
  EXPECT_GE(pairs, 20u);
}

// package://NAME/... as ROS resolves it: the package whose package.xml says NAME, anywhere under a
// ROS_PACKAGE_PATH folder, whatever its folder is called (issue 31).
TEST_F(UrdfTest, PackageUrlsResolveThroughRosPackagePathByThePackagesDeclaredName) {
  const MeshBox box;
  testing::write_text(dir / "ws/src/models_repo/package.xml", "<package format=\"2\"><name>lab_kitchen</name></package>");
  testing::write_text(dir / "ws/src/models_repo/meshes/box.obj", box.obj());
  testing::write_text(dir / "ws/src/decoy/lab_kitchen/meshes/box.obj", "v 0 0 0\n");  // a folder of that name inside another package
  testing::write_text(dir / "ws/src/decoy/package.xml", "<package format=\"2\"><name>decoy</name></package>");
  testing::write_text(dir / "elsewhere/scene.urdf", "<robot name=\"m\"><link name=\"part\"><visual><geometry>"
                                                    "<mesh filename=\"package://lab_kitchen/meshes/box.obj\"/></geometry></visual></link></robot>");
  ::unsetenv("ROS_PACKAGE_PATH");
  try {
    load_urdf_scene(dir / "elsewhere/scene.urdf");
    ADD_FAILURE() << "a package nowhere to be found was found";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ROS_PACKAGE_PATH"), std::string::npos) << e.what();
  }
  ::setenv("ROS_PACKAGE_PATH", ("/nonexistent:" + (dir / "ws").string()).c_str(), 1);
  const Eigen::AlignedBox3d bounds = visual_bounds(load_urdf_scene(dir / "elsewhere/scene.urdf").scene.links.at(0).visuals.at(0));
  ::unsetenv("ROS_PACKAGE_PATH");
  EXPECT_TRUE(bounds.max().isApprox(Eigen::Vector3d(0.2, 0.1, 0.1), 1e-6)) << bounds.max().transpose();
}

TEST_F(UrdfTest, AFloatingOrPlanarJointHoldsItsChildAtTheJointsOrigin) {
  testing::write_text(
      dir / "f.urdf",
      "<robot name=\"f\"><link name=\"a\"/><link name=\"cup\"><visual><geometry><box size=\"0.1 0.1 0.1\"/></geometry>"
      "</visual></link><link name=\"tray\"/><joint name=\"free\" type=\"floating\"><parent link=\"a\"/><child "
      "link=\"cup\"/>"
      "<origin xyz=\"1 2 0.9\"/></joint><joint name=\"slide\" type=\"planar\"><parent link=\"a\"/><child "
      "link=\"tray\"/>"
      "<origin xyz=\"0 0 0.5\"/><axis xyz=\"0 0 1\"/></joint></robot>");
  const UrdfScene loaded = load_urdf_scene(dir / "f.urdf");
  const int cup = loaded.scene.find_link("cup");
  ASSERT_GE(cup, 0);
  EXPECT_NEAR((loaded.scene.world_from_link()[cup].translation() - Eigen::Vector3d(1, 2, 0.9)).norm(), 0, 1e-12);
  for (const auto& j : loaded.scene.joints) EXPECT_EQ(j.type, JointType::Fixed);
  ASSERT_EQ(loaded.warnings.size(), 2u);
  EXPECT_NE(loaded.warnings[0].find("floating"), std::string::npos);
}

TEST_F(UrdfTest, BadScenesAreInputErrorsNamingTheFile) {
  auto message = [&](const std::string& text) {
    testing::write_text(dir / "bad.urdf", text);
    try {
      load_urdf_scene(dir / "bad.urdf");
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir / "bad.urdf").string());
      return e.problem();
    }
    return std::string();
  };
  const std::string links = "<link name=\"a\"/><link name=\"b\"/>";
  EXPECT_FALSE(message("<robot name=\"x\">" + links +
                       "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>"
                       "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint></robot>")
                   .empty());
  EXPECT_NE(message("<robot name=\"x\"><link name=\"a\"><visual><geometry><mesh filename=\"gone.stl\"/></geometry></visual></link></robot>")
                .find("not found"),
            std::string::npos);
  EXPECT_NE(message("<robot name=\"x\"><link name=\"a\"></robot>").find("not"), std::string::npos);
  EXPECT_NE(message("<robot name=\"x\"><macro name=\"m\" params=\"p\"><link name=\"${q}\"/></macro><m p=\"1\"/></robot>")
                .find("unknown property 'q'"),
            std::string::npos);
}

TEST(IasKitchen, ExpandsToTheModelsLinksJointsAndHandles) {
  const auto model = testing::mirror_file(kIasModel);
  if (model.empty()) GTEST_SKIP() << "real-data mirror not found";
  const UrdfScene loaded = load_urdf_scene(model);
  std::map<JointType, int> joints;
  for (const auto& j : loaded.scene.joints) ++joints[j.type];
  EXPECT_EQ(loaded.scene.links.size(), 183u);
  EXPECT_EQ(joints[JointType::Prismatic], 21);
  EXPECT_EQ(joints[JointType::Continuous], 1);
  EXPECT_EQ(loaded.warnings.size(), 3u);  // the unbalanced ')' of the three inertia expressions
  // Types from structure and shape, never from names.
  const auto objects = truth_objects(loaded.scene);
  std::map<ObjectType, int> count;
  for (const auto& o : objects) {
    ++count[o.type];
    if (o.type == ObjectType::Handle) {
      ASSERT_GE(o.parent, 0);
      EXPECT_TRUE(objects[o.parent].type == ObjectType::Drawer || objects[o.parent].type == ObjectType::Door) << o.id;
    }
    if (o.type == ObjectType::Drawer) {
      EXPECT_NEAR(o.joint->upper, 0.48, 1e-12);  // the model's drawers open 0 to 0.48 m
    }
  }
  EXPECT_EQ(count[ObjectType::Drawer], 21);
  EXPECT_EQ(count[ObjectType::Door], 1);  // the fridge
  EXPECT_EQ(count[ObjectType::Handle], 22);
  EXPECT_EQ(count[ObjectType::CounterTop], 4);
  EXPECT_EQ(count[ObjectType::Table], 1);
  EXPECT_EQ(count[ObjectType::Wall], 2);
  // Seven shelves: the rack's three boards, the wall shelf's three and the free top of the
  // 0.555 m cuboid block (a support surface too, whatever its link says).
  EXPECT_EQ(count[ObjectType::Shelf], 7);
  EXPECT_EQ(loaded.scene.links[loaded.scene.find_link("cuboid_top_link")].type, ObjectType::Shelf);
}

// A solid block's free top is a support surface; a block with a board on it is not (the board is).
// A control knob on a revolute joint of its own (as many labs model an oven's) is a knob, not a
// door; the door it sits beside stays a door (issue 31).
TEST_F(UrdfTest, AKnobOnARevoluteJointIsAKnobNotADoor) {
  testing::write_text(
      dir / "s.urdf",
      "<robot name=\"s\"><link name=\"oven\"><visual><geometry><box size=\"0.6 0.6 0.9\"/></geometry></visual></link>"
      "<link name=\"door\"><visual><origin xyz=\"0 0 0.3\"/><geometry><box size=\"0.02 0.58 "
      "0.6\"/></geometry></visual></link>"
      "<link name=\"knob\"><visual><geometry><cylinder radius=\"0.02\" length=\"0.03\"/></geometry></visual></link>"
      "<joint name=\"d\" type=\"revolute\"><parent link=\"oven\"/><child link=\"door\"/><origin xyz=\"0.31 0 -0.1\"/>"
      "<axis xyz=\"0 1 0\"/><limit lower=\"0\" upper=\"1.5\" effort=\"1\" velocity=\"1\"/></joint>"
      "<joint name=\"k\" type=\"continuous\"><parent link=\"oven\"/><child link=\"knob\"/><origin xyz=\"0.32 0.2 "
      "0.35\" rpy=\"0 1.5708 0\"/>"
      "<axis xyz=\"0 0 1\"/></joint></robot>");
  const UrdfScene loaded = load_urdf_scene(dir / "s.urdf");
  EXPECT_EQ(loaded.scene.links[loaded.scene.find_link("knob")].type, ObjectType::Knob);
  EXPECT_EQ(loaded.scene.links[loaded.scene.find_link("door")].type, ObjectType::Door);
}

TEST_F(UrdfTest, ABlocksFreeTopIsASupportSurface) {
  testing::write_text(dir / "s.urdf",
                      "<robot name=\"s\"><link name=\"room\"/>"
                      "<link name=\"block\"><visual><origin xyz=\"0 0 0.3\"/><geometry><box size=\"0.5 0.8 0.6\"/></geometry></visual></link>"
                      "<link name=\"base\"><visual><origin xyz=\"2 0 0.4\"/><geometry><box size=\"0.5 0.8 0.8\"/></geometry></visual></link>"
                      "<link name=\"board\"><visual><origin xyz=\"2 0 0.815\"/><geometry><box size=\"0.5 0.8 0.03\"/></geometry></visual></link>"
                      "<joint name=\"a\" type=\"fixed\"><parent link=\"room\"/><child link=\"block\"/></joint>"
                      "<joint name=\"b\" type=\"fixed\"><parent link=\"room\"/><child link=\"base\"/></joint>"
                      "<joint name=\"c\" type=\"fixed\"><parent link=\"room\"/><child link=\"board\"/></joint></robot>");
  const UrdfScene loaded = load_urdf_scene(dir / "s.urdf");
  EXPECT_EQ(loaded.scene.links[loaded.scene.find_link("block")].type, ObjectType::Shelf);
  EXPECT_EQ(loaded.scene.links[loaded.scene.find_link("base")].type, ObjectType::None);
  EXPECT_NE(loaded.scene.links[loaded.scene.find_link("board")].type, ObjectType::None);
}

// A kitchen whose walls are four boards (as semap writes its generated kitchens): the room is
// its own, with a floor and ceiling added; a model with walls on two sides only gets walls around.
TEST_F(UrdfTest, FourWallBoardsAreTheModelsOwnRoomTwoAreNot) {
  auto scene_with_walls = [&](int walls) {
    std::string urdf =
        "<robot name=\"s\"><link name=\"room\"/>"
        "<link name=\"block\"><visual><origin xyz=\"2 0.3 0.45\"/><geometry><box size=\"1.2 0.6 0.9\"/>"
        "</geometry></visual></link><joint name=\"b\" type=\"fixed\"><parent link=\"room\"/>"
        "<child link=\"block\"/></joint>";
    const char* boards[4] = {
        "2 -0.05 1.35\"/><geometry><box size=\"4.2 0.1 2.7", "2 3.55 1.35\"/><geometry><box size=\"4.2 0.1 2.7",
        "-0.05 1.75 1.35\"/><geometry><box size=\"0.1 3.5 2.7", "4.05 1.75 1.35\"/><geometry><box size=\"0.1 3.5 2.7"};
    for (int w = 0; w < walls; ++w)
      urdf += "<link name=\"wall_" + std::to_string(w) + "\"><visual><origin xyz=\"" + boards[w] +
              "\"/></geometry></visual></link><joint name=\"w" + std::to_string(w) +
              "\" type=\"fixed\"><parent link=\"room\"/><child link=\"wall_" + std::to_string(w) + "\"/></joint>";
    testing::write_text(dir / "s.urdf", urdf + "</robot>");
    UrdfScene loaded = load_urdf_scene(dir / "s.urdf");
    for (int w = 0; w < walls; ++w)
      EXPECT_EQ(loaded.scene.links[std::size_t(loaded.scene.find_link("wall_" + std::to_string(w)))].type,
                ObjectType::Wall);
    enclose_in_room(loaded.scene, 1.0, 2.75);
    return loaded.scene;
  };
  const Scene own = scene_with_walls(4);
  EXPECT_EQ(own.find_link("room_wall_south"), -1);
  EXPECT_GE(own.find_link("room_floor"), 0);
  EXPECT_GE(scene_with_walls(2).find_link("room_wall_south"), 0);
}

// Walls added around a model leave no strip for the robot behind its kitchen: right behind the
// model's own wall and behind a row of drawers that open away from the side; `margin` out on
// the sides the robot may need (the IAS kitchen's scans from the strip behind its main wall
// ended 6-20 cm off).
TEST_F(UrdfTest, TheAddedRoomLeavesNoStripBehindTheModelsWallOrItsFurnituresBacks) {
  auto walls_around = [&](bool drawer_faces_south) {
    const std::string front_y = drawer_faces_south ? "-0.01" : "0.61", axis = drawer_faces_south ? "0 -1 0" : "0 1 0";
    testing::write_text(
        dir / "s.urdf",
        "<robot name=\"s\"><link name=\"room\"/>"
        "<link name=\"wall\"><visual><origin xyz=\"-0.05 1.75 1.35\"/><geometry><box size=\"0.1 3.5 2.7\"/>"
        "</geometry></visual></link><joint name=\"w\" type=\"fixed\"><parent link=\"room\"/>"
        "<child link=\"wall\"/></joint>"
        "<link name=\"block\"><visual><origin xyz=\"2 0.3 0.45\"/><geometry><box size=\"1.2 0.6 0.9\"/>"
        "</geometry></visual></link><joint name=\"b\" type=\"fixed\"><parent link=\"room\"/>"
        "<child link=\"block\"/></joint>"
        "<link name=\"drawer\"><visual><geometry><box size=\"0.5 0.02 0.2\"/></geometry></visual></link>"
        "<joint name=\"d\" type=\"prismatic\"><parent link=\"block\"/><child link=\"drawer\"/>"
        "<origin xyz=\"2 " +
            front_y + " 0.6\"/><axis xyz=\"" + axis +
            "\"/><limit lower=\"0\" upper=\"0.4\" effort=\"1\" velocity=\"1\"/></joint></robot>");
    UrdfScene loaded = load_urdf_scene(dir / "s.urdf");
    EXPECT_EQ(loaded.scene.links[std::size_t(loaded.scene.find_link("drawer"))].type, ObjectType::Drawer);
    enclose_in_room(loaded.scene, 1.0, 2.75);
    std::map<std::string, Eigen::Vector3d> centre;
    for (const char* name : {"room_wall_west", "room_wall_south", "room_wall_north", "room_wall_east"}) {
      const int link = loaded.scene.find_link(name);
      EXPECT_GE(link, 0) << name;
      if (link >= 0)
        centre[name] = loaded.scene.joints[std::size_t(loaded.scene.links[std::size_t(link)].parent_joint)]
                           .parent_from_joint.translation();
    }
    return centre;
  };
  const auto backs = walls_around(false);
  EXPECT_NEAR(backs.at("room_wall_west").x(), -0.15, 1e-6);   // right behind the model's own wall
  EXPECT_NEAR(backs.at("room_wall_south").y(), -0.05, 1e-6);  // right behind the drawers' block
  EXPECT_NEAR(backs.at("room_wall_north").y(), 3.5 + 1.05, 1e-6);
  EXPECT_NEAR(backs.at("room_wall_east").x(), 2.6 + 1.05, 1e-6);
  // A drawer that opens towards the side needs room in front of it.
  const auto facing = walls_around(true);
  EXPECT_NEAR(facing.at("room_wall_south").y(), -0.02 - 1.05, 1e-6);
}

// The IAI apartment (another lab's model: Collada meshes, mesh handles, empty frames between
// joints, its own walls), typed from structure: the counts are the model's own, by hand from its
// joints and links (issue 31).
TEST(IaiApartment, TheTruthTypesEveryDrawerDoorAndHandleTheModelHas) {
  const fs::path urdf = testing::mirror_file(
      "code-iai/iai_maps/4d00cf3adcb89767d5992039af4b3a1afaf808f2/iai_apartment/urdf/apartment.urdf");
  if (urdf.empty()) GTEST_SKIP() << "real-data mirror not found";
  // Its URDF names two meshes the snapshot lacks: refused, naming the link, unless skipped.
  try {
    load_urdf_scene(urdf);
    ADD_FAILURE() << "a missing mesh was not refused";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("link oven: mesh package://iai_apartment/meshes/cabinet01/oven.dae not found"),
              std::string::npos)
        << e.problem();
  }
  UrdfScene loaded = load_urdf_scene(urdf, true);
  ASSERT_EQ(loaded.skipped.size(), 2u);
  EXPECT_EQ(loaded.skipped[0].link, "oven");
  EXPECT_EQ(loaded.skipped[1].link, "windows");
  const auto objects = truth_objects(loaded.scene);
  std::map<ObjectType, int> count;
  std::map<std::string, int> containers;
  for (const auto& o : objects) {
    ++count[o.type];
    if (!o.container.empty()) ++containers[o.container];
    if (o.type == ObjectType::Handle) {
      ASSERT_GE(o.parent, 0) << o.id;
      EXPECT_TRUE(objects[o.parent].type == ObjectType::Drawer || objects[o.parent].type == ObjectType::Door) << o.id;
    }
  }
  EXPECT_EQ(count[ObjectType::Drawer], 23);  // 27 prismatic joints, 4 of them carrying an empty frame
  EXPECT_EQ(count[ObjectType::Door], 11);    // wardrobe 2, cabinets 1, 2, 3 (2), 4 (2), 7, 12 (2)
  EXPECT_EQ(count[ObjectType::Handle], 27);  // 24 handle meshes, the rack's box, the wardrobe's 2
  EXPECT_EQ(count[ObjectType::Knob], 0);
  EXPECT_EQ(count[ObjectType::Unknown], 2);  // the tap's body and lever: they turn, but are no fronts
  EXPECT_EQ(count[ObjectType::CounterTop], 2);
  auto type_of = [&](const char* link) { return loaded.scene.links[std::size_t(loaded.scene.find_link(link))].type; };
  EXPECT_EQ(type_of("walls"), ObjectType::Wall);
  EXPECT_EQ(type_of("island_countertop"), ObjectType::CounterTop);
  EXPECT_EQ(type_of("sink"), ObjectType::None);                      // a basin, not a surface
  EXPECT_EQ(type_of("cabinet1_coloksu_level5"), ObjectType::Shelf);  // a board inside a cupboard
  EXPECT_EQ(containers["dishwasher"], 1);                            // cabinet7's bottom-hinged door, no knobs over it
  EXPECT_EQ(containers["drawer"], 23);
  // Its own walls: a floor and a ceiling are added, no second room around it.
  enclose_in_room(loaded.scene, 1.0, 2.75);
  EXPECT_EQ(loaded.scene.find_link("room_wall_south"), -1);
  EXPECT_GE(loaded.scene.find_link("room_floor"), 0);
}

// Another lab's structures, small: a door behind an empty frame on a joint, a mesh-free handle
// flush on a drawer's face, a tap turning about itself, a bottom-hinged door with a knob over it.
TEST_F(UrdfTest, FrontsHandlesAndAppliancesAreTypedFromTheirStructure) {
  const std::string limit = "<limit lower=\"0\" upper=\"1.5\" effort=\"1\" velocity=\"1\"/>";
  testing::write_text(
      dir / "s.urdf",
      "<robot name=\"s\"><link name=\"block\"><visual><origin xyz=\"0 0.3 0.45\"/><geometry><box size=\"0.6 1.8 "
      "0.9\"/></geometry></visual></link>"
      // an empty frame that slides, carrying a side-hinged door
      "<link name=\"frame\"/><link name=\"door\"><visual><origin xyz=\"0 0.3 0.4\"/><geometry><box size=\"0.02 0.6 "
      "0.78\"/></geometry></visual></link>"
      "<joint name=\"slide\" type=\"prismatic\"><parent link=\"block\"/><child link=\"frame\"/><origin xyz=\"0.31 -0.6 "
      "0.05\"/>"
      "<axis xyz=\"1 0 0\"/>" +
          limit +
          "</joint>"
          "<joint name=\"hinge\" type=\"revolute\"><parent link=\"frame\"/><child link=\"door\"/><axis xyz=\"0 0 "
          "1\"/>" +
          limit +
          "</joint>"
          "<link name=\"grip\"><visual><origin xyz=\"0.02 0.55 0.6\"/><geometry><box size=\"0.03 0.02 "
          "0.15\"/></geometry></visual></link>"
          "<joint name=\"g\" type=\"fixed\"><parent link=\"door\"/><child link=\"grip\"/></joint>"
          // a bottom-hinged door with a knob on the panel above it
          "<link name=\"flap\"><visual><origin xyz=\"0 0.3 0.3\"/><geometry><box size=\"0.02 0.6 "
          "0.6\"/></geometry></visual></link>"
          "<joint name=\"tilt\" type=\"revolute\"><parent link=\"block\"/><child link=\"flap\"/><origin xyz=\"0.31 0 "
          "0.1\"/>"
          "<axis xyz=\"0 -1 0\"/>" +
          limit +
          "</joint>"
          "<link name=\"knob\"><visual><geometry><cylinder radius=\"0.02\" length=\"0.03\"/></geometry></visual></link>"
          "<joint name=\"turn\" type=\"continuous\"><parent link=\"block\"/><child link=\"knob\"/><origin xyz=\"0.32 "
          "0.3 0.8\" rpy=\"0 1.5708 0\"/>"
          "<axis xyz=\"0 0 1\"/></joint>"
          // a tap: turns about a vertical axis through itself
          "<link name=\"tap\"><visual><origin xyz=\"0.03 0 0.15\"/><geometry><box size=\"0.3 0.05 "
          "0.3\"/></geometry></visual></link>"
          "<joint name=\"swivel\" type=\"revolute\"><parent link=\"block\"/><child link=\"tap\"/><origin xyz=\"0 1 "
          "0.9\"/>"
          "<axis xyz=\"0 0 1\"/>" +
          limit + "</joint></robot>");
  const UrdfScene loaded = load_urdf_scene(dir / "s.urdf");
  auto type_of = [&](const char* link) { return loaded.scene.links[std::size_t(loaded.scene.find_link(link))].type; };
  EXPECT_EQ(type_of("frame"), ObjectType::None);  // no geometry: the door is the front
  EXPECT_EQ(type_of("door"), ObjectType::Door);
  EXPECT_EQ(type_of("grip"), ObjectType::Handle);
  EXPECT_EQ(type_of("flap"), ObjectType::Door);
  EXPECT_EQ(type_of("knob"), ObjectType::Knob);
  EXPECT_EQ(type_of("tap"), ObjectType::Unknown);
  const auto objects = truth_objects(loaded.scene);
  auto object = [&](const char* id) {
    for (const auto& o : objects)
      if (o.id == id) return o;
    ADD_FAILURE() << id;
    return TruthObject();
  };
  EXPECT_EQ(object("door").container, "cupboard");
  EXPECT_EQ(object("flap").container, "oven");  // bottom-hinged, a knob over it
  ASSERT_GE(object("knob").front, 0);
  EXPECT_EQ(objects[std::size_t(object("knob").front)].id, "flap");
}

// A generated kitchen written as URDF and read back is typed from its structure as its generator
// typed it: every drawer, door, handle and knob, the counter top, the table, the shelves, the room
// (the generator's appliances are their fronts' containers, not links of their own).
// With mesh_fixtures its handles and knobs are triangle meshes (OBJ files beside the URDF), as
// most labs' models give them: typed the same.
TEST_F(UrdfTest, AGeneratedKitchenThroughUrdfIsTypedAsItsGeneratorTypedIt) {
  for (const std::uint64_t seed : {1u, 2u, 3u, 7u}) {
    KitchenParams params;
    params.seed = seed;
    params.mesh_fixtures = seed % 2 == 1;
    const Scene generated = generate_kitchen(params);
    std::vector<std::pair<std::string, std::string>> meshes;
    testing::write_text(dir / "kitchen.urdf", scene_to_urdf(generated, &meshes));
    EXPECT_EQ(meshes.empty(), !params.mesh_fixtures);
    for (const auto& [file, text] : meshes) testing::write_text(dir / file, text);
    const UrdfScene loaded = load_urdf_scene(dir / "kitchen.urdf");
    for (const auto& link : loaded.scene.links)
      if (link.type == ObjectType::Handle || link.type == ObjectType::Knob)
        EXPECT_EQ(link.visuals.front().shape == Shape::Mesh, params.mesh_fixtures) << link.name;
    ASSERT_EQ(loaded.scene.links.size(), generated.links.size());
    int fronts = 0;
    for (const auto& link : generated.links) {
      if (link.type == ObjectType::Appliance) continue;
      const auto& read = loaded.scene.links[std::size_t(loaded.scene.find_link(link.name))];
      EXPECT_EQ(to_string(read.type), to_string(link.type))
          << "seed " << seed << ": " << link.name << " (" << read.type_reason << ")";
      fronts += link.type == ObjectType::Drawer || link.type == ObjectType::Door;
    }
    EXPECT_GE(fronts, 8) << seed;
  }
}

// A kitchen laid out at 30 degrees in its map's frame (as a lab's model placed in its building
// is): typed as when it is aligned, and its scan poses inside its own walls, not in the corners
// between them and a room drawn along the world's axes.
TEST_F(UrdfTest, AModelTurnedInItsFrameIsTypedAndScannedInItsOwnAxes) {
  KitchenParams params;
  params.seed = 3;
  const Scene generated = generate_kitchen(params);
  std::string urdf = scene_to_urdf(generated);
  const std::size_t body = urdf.find('>', urdf.find("<robot")) + 1;
  urdf.insert(body,
              "<link name=\"map\"/><joint name=\"map_joint\" type=\"fixed\"><parent link=\"map\"/><child link=\"" +
                  generated.links[std::size_t(generated.root())].name +
                  "\"/><origin xyz=\"0.4 -0.3 0\" rpy=\"0 0 0.5236\"/></joint>");
  testing::write_text(dir / "turned.urdf", urdf);
  UrdfScene loaded = load_urdf_scene(dir / "turned.urdf");
  EXPECT_NEAR(model_yaw(loaded.scene), 0.5236, 1e-3);
  EXPECT_EQ(model_yaw(generated), 0.0);
  for (const auto& link : generated.links) {
    if (link.type == ObjectType::Appliance) continue;
    EXPECT_EQ(to_string(loaded.scene.links[std::size_t(loaded.scene.find_link(link.name))].type), to_string(link.type))
        << link.name;
  }
  Scene& scene = loaded.scene;
  enclose_in_room(scene, 1.0, 2.7);
  const int floor = scene.find_link("floor");
  ASSERT_GE(floor, 0);
  std::vector<Eigen::Vector2d> corners;
  const Eigen::AlignedBox3d floor_box = primitive_extent(scene.links[std::size_t(floor)].visuals[0]);
  const Eigen::Isometry3d world_from_floor =
      scene.world_from_link()[std::size_t(floor)] * scene.links[std::size_t(floor)].visuals[0].link_from_visual;
  for (int c = 0; c < 8; ++c)
    corners.push_back((world_from_floor * floor_box.corner(Eigen::AlignedBox3d::CornerType(c))).head<2>());
  const auto inside_walls = convex_hull(corners);
  const auto poses = choose_scan_poses(scene, 12, 0.45, 1);
  ASSERT_EQ(poses.size(), 12u);
  for (const auto& p : poses) EXPECT_TRUE(inside_convex(inside_walls, Eigen::Vector2d(p.x, p.y))) << p.x << " " << p.y;
}

TEST_F(UrdfTest, IasExpansionPassesCheckUrdf) {
  const auto model = testing::mirror_file(kIasModel);
  if (model.empty()) GTEST_SKIP() << "real-data mirror not found";
  testing::write_text(dir / "ias.urdf", load_urdf_scene(model).urdf);
  // check_urdf (Debian's liburdfdom-tools) is the reference parser of the format.
  const auto r = testing::run({"check_urdf", (dir / "ias.urdf").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stdout_text.find("Successfully Parsed XML"), std::string::npos);
  EXPECT_EQ(r.stderr_text.find("Error"), std::string::npos) << r.stderr_text.substr(0, 500);
  // The tree lists each link but the root as "child(N):  name".
  std::size_t children = 0;
  for (std::size_t at = 0; (at = r.stdout_text.find("child(", at)) != std::string::npos; ++at)
    children += std::isdigit(static_cast<unsigned char>(r.stdout_text[at + 6])) != 0;
  EXPECT_EQ(children + 1, 183u);
}

}  // namespace
}  // namespace semap::simulate
