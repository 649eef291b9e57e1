// The semantic map: assembling it from planes, fronts and openings (types by evidence,
// kitchenettes, snapped edges, what is missing), its file, the queries with subclass reasoning,
// and the OWL export answering the same queries in SWI-Prolog.
#include <gtest/gtest.h>
#include <unistd.h>

#include <set>
#include <sstream>

#include "assemble.hpp"
#include "export.hpp"
#include "map_metrics.hpp"
#include "query.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/provenance.hpp"
#include "test_support.hpp"

namespace semap::semantic_map {
namespace {

// A kitchen wall of fronts at y = 0.6 (the room at y > 0.6), a counter top at 0.9 m over x 0-2,
// a table at 0.75 m further out; fronts: a drawer, an oven door hinged at the bottom with a
// knob above it, a refrigerator door 1.5 m tall, and one front that was not opened.
struct Scene {
  planes::PlaneSet planes;
  fixtures::FixtureSet fixtures;
  std::vector<fronts::Hypothesis> hypotheses;
  std::vector<Opening> openings;
};

planes::Plane plane(const Eigen::Vector4d& coefficients, planes::Label label, double u0, double v0, double u1, double v1) {
  planes::Plane p;
  p.coefficients = coefficients;
  p.label = label;
  p.hull = {{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}};
  p.inliers = {0, 1, 2};
  return p;
}

fronts::Hypothesis front(const planes::PlaneSet& set, int plane_index, double x0, double z0, double x1, double z1, std::vector<int> fixtures,
                         const std::string& why) {
  fronts::Hypothesis h;
  h.plane = plane_index;
  h.fixtures = std::move(fixtures);
  const PlaneFrame frame = set.planes[std::size_t(plane_index)].frame(set.up());
  const Eigen::Vector2d a = frame.to_plane({x0, 0.6, z0}), b = frame.to_plane({x1, 0.6, z1});
  h.low = a.cwiseMin(b), h.high = a.cwiseMax(b);
  h.corners = {frame.from_plane(h.low), frame.from_plane({h.high.x(), h.low.y()}), frame.from_plane(h.high), frame.from_plane({h.low.x(), h.high.y()})};
  h.why = why;
  return h;
}

Scene kitchen() {
  Scene s;
  s.planes.planes.push_back(plane({0, 0, 1, 0}, planes::Label::Floor, 0, 0, 4, 4));
  s.planes.planes.push_back(plane({0, 1, 0, -0.6}, planes::Label::Front, -3, 0, 0, 2));
  const PlaneFrame top = PlaneFrame({0, 0, 1, -0.9}, Eigen::Vector3d::UnitZ());
  const Eigen::Vector2d t0 = top.to_plane({0, 0, 0.9}), t1 = top.to_plane({2, 0.6, 0.9});
  s.planes.planes.push_back(plane({0, 0, 1, -0.9}, planes::Label::CounterTop, std::min(t0.x(), t1.x()), std::min(t0.y(), t1.y()), std::max(t0.x(), t1.x()),
                                  std::max(t0.y(), t1.y())));
  const Eigen::Vector2d a0 = top.to_plane({0.5, 1.5, 0.75}), a1 = top.to_plane({1.5, 2.3, 0.75});
  s.planes.planes.push_back(plane({0, 0, 1, -0.75}, planes::Label::Table, std::min(a0.x(), a1.x()), std::min(a0.y(), a1.y()), std::max(a0.x(), a1.x()),
                                  std::max(a0.y(), a1.y())));
  s.planes.cloud_points = s.fixtures.cloud_points = 3;
  // Handles 0-3 (drawer, oven, fridge, the front not opened), one knob (fixture 4) above the oven.
  for (const auto& [a, b] : std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>{{{0.1, 0.64, 0.75}, {0.3, 0.64, 0.75}},
                                                                                   {{0.7, 0.64, 0.7}, {1.0, 0.64, 0.7}},
                                                                                   {{2.15, 0.64, 0.8}, {2.15, 0.64, 1.2}},
                                                                                   {{1.5, 0.64, 0.5}, {1.7, 0.64, 0.5}}})
    s.fixtures.handles.push_back({1, a, b, 0.01, {}});
  s.fixtures.knobs.push_back({1, {0.8, 0.62, 0.82}, 0.02, {}});
  s.hypotheses.push_back(front(s.planes, 1, 0.0, 0.6, 0.4, 0.85, {0}, "opened (interaction_000)"));   // drawer
  s.hypotheses.push_back(front(s.planes, 1, 0.41, 0.1, 1.2, 0.78, {1}, "opened (interaction_001)"));  // oven, 1 cm from the drawer
  s.hypotheses.push_back(front(s.planes, 1, 2.0, 0.1, 2.6, 1.6, {2}, "opened (interaction_002)"));    // refrigerator
  s.hypotheses.push_back(front(s.planes, 1, 1.3, 0.1, 1.9, 0.6, {3}, ""));                            // not opened
  Opening drawer{"interaction_000", JointType::Prismatic, {0, 1, 0}, {0.2, 0.64, 0.75}, 0.4, 0.45, Eigen::Isometry3d::Identity()};
  Opening oven{"interaction_001", JointType::Revolute, {-1, 0, 0}, {0.8, 0.6, 0.1}, 1.5, 0.5, Eigen::Isometry3d::Identity()};
  Opening fridge{"interaction_002", JointType::Revolute, {0, 0, 1}, {2.6, 0.6, 0.8}, 1.6, 0.6, Eigen::Isometry3d::Identity()};
  s.openings = {drawer, oven, fridge};
  return s;
}

SemanticMap assemble(const Scene& s) {
  Inputs in;
  in.planes = &s.planes;
  in.fixtures = &s.fixtures;
  in.hypotheses = &s.hypotheses;
  in.openings = &s.openings;
  return assemble_map(in, Params{});
}

const MapObject& of_type(const SemanticMap& map, ObjectType type) {
  for (const auto& o : map.objects)
    if (o.type == type) return o;
  throw std::runtime_error("no " + to_string(type) + " in the map");
}

TEST(SnapEdges, NeighboursShareTheEdgeTheyNearlyShare) {
  std::vector<Eigen::Vector2d> low = {{0, 0}, {0.61, 0.005}, {3, 0}}, high = {{0.6, 0.7}, {1.2, 0.7}, {3.5, 0.7}};
  EXPECT_GT(snap_edges(low, high, 0.02), 0u);
  EXPECT_DOUBLE_EQ(high[0].x(), low[1].x());  // the 1 cm gap closed at its middle
  EXPECT_NEAR(high[0].x(), 0.605, 1e-12);
  EXPECT_DOUBLE_EQ(low[0].y(), low[1].y());   // bottoms aligned
  EXPECT_DOUBLE_EQ(low[2].x(), 3.0);          // far away: untouched
}

TEST(AssembleMap, OpenedFrontsBecomeContainersOfTheKindTheEvidenceSays) {
  const auto map = assemble(kitchen());
  const auto& drawer = of_type(map, ObjectType::Drawer);
  EXPECT_EQ(drawer.joint.type, JointType::Prismatic);
  EXPECT_NEAR(drawer.joint.upper, 0.4, 1e-12);
  EXPECT_NEAR(drawer.extents.x(), 0.45, 1e-12);  // its depth, measured by opening
  // Its box reaches back from the front's face into the furniture.
  EXPECT_NEAR(drawer.pose.translation().y(), 0.6 - 0.45 / 2, 1e-9);
  const auto& oven = of_type(map, ObjectType::Oven);  // hinged at the bottom, a knob above it
  EXPECT_NE(oven.evidence.find("control knob"), std::string::npos);
  const auto& fridge = of_type(map, ObjectType::Refrigerator);  // side-hinged, 1.5 m tall
  EXPECT_EQ(fridge.parent, -1);  // taller than the counter top: not under it
  // The drawer and the oven stand under the counter top: one kitchenette with it.
  const int kitchenette = map.find("kitchenette_0");
  ASSERT_GE(kitchenette, 0);
  EXPECT_EQ(drawer.parent, kitchenette);
  EXPECT_EQ(oven.parent, kitchenette);
  EXPECT_EQ(map.objects[std::size_t(map.find("counter_top_0"))].parent, kitchenette);
  // The doors: the oven's turns on it; the drawer's front is fixed to the drawer.
  for (int part : map.parts(map.find(oven.name)))
    if (map.objects[std::size_t(part)].type == ObjectType::Door) EXPECT_EQ(map.objects[std::size_t(part)].joint.type, JointType::Revolute);
  // The front not opened gets a container by its shape (0.6 m wide, 0.5 m tall, a horizontal
  // handle: a drawer's), no joint and no depth, and is listed.
  int lone_doors = 0, by_shape = 0;
  for (const auto& o : map.objects) {
    lone_doors += o.type == ObjectType::Door && o.parent == -1;
    if (is_container(o.type) && o.evidence.find("not opened") != std::string::npos) {
      ++by_shape;
      EXPECT_EQ(o.type, ObjectType::Drawer);
      EXPECT_EQ(o.joint.type, JointType::None);
      EXPECT_NE(o.evidence.find("by its shape"), std::string::npos) << o.evidence;
    }
  }
  EXPECT_EQ(lone_doors, 0);
  EXPECT_EQ(by_shape, 1);
  bool listed = false;
  for (const auto& line : map.missing) listed |= line.find("not opened") != std::string::npos;
  EXPECT_TRUE(listed);
  // The drawer's and the oven's fronts were 1 cm apart: snapped to one edge.
  double drawer_right = 0, oven_left = 1;
  for (const auto& o : map.objects) {
    if (o.type != ObjectType::Door || o.parent < 0) continue;
    const double left = o.pose.translation().x() - o.extents.y() / 2, right = o.pose.translation().x() + o.extents.y() / 2;
    if (map.objects[std::size_t(o.parent)].type == ObjectType::Drawer &&
        map.objects[std::size_t(o.parent)].joint.type == JointType::Prismatic)
      drawer_right = right;
    if (map.objects[std::size_t(o.parent)].type == ObjectType::Oven) oven_left = left;
  }
  EXPECT_NEAR(drawer_right, oven_left, 1e-9);
}

// A surface of the scans, its outline x0-x1, y0-y1 at `height`, in the surfaces' own frame.
surfaces::StoredSurface scan_surface(const surfaces::Frame& frame, double x0, double y0, double x1, double y1, double height) {
  surfaces::StoredSurface s;
  s.height = height;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}})
    s.hull.push_back(frame.level(Eigen::Vector3f(float(x), float(y), float(height))));
  s.scans = {0, 2};
  return s;
}

// semap-surfaces' surfaces join the map: one on a plane's surface confirms it, the others are
// new objects by what is under them and their height; a counter top only the scans found still
// makes the kitchenette with the containers under it.
TEST(AssembleMap, SurfacesOfTheScansConfirmAPlaneOrJoinTheMapByWhatIsUnderThem) {
  Scene s = kitchen();
  s.planes.planes.erase(s.planes.planes.begin() + 2);  // no counter-top plane: the scans' surface stands in
  surfaces::SurfaceFile file;
  file.frame = surfaces::Frame(Eigen::Vector3d::UnitZ());
  file.surfaces = {scan_surface(file.frame, 0, 0, 2, 0.6, 0.9),          // over the drawer and the oven
                   scan_surface(file.frame, 0.6, 1.6, 1.4, 2.2, 0.76),    // on the table plane (1 cm up)
                   scan_surface(file.frame, 3.0, 3.0, 3.4, 3.3, 1.2),     // alone, high: a shelf
                   scan_surface(file.frame, 3.0, 0.5, 3.6, 1.3, 0.7),     // alone, at table height
                   scan_surface(file.frame, 3.0, 2.0, 3.35, 2.9, 0.6)};   // at table height but a shelf board's 0.35 m deep
  Inputs in;
  in.planes = &s.planes;
  in.fixtures = &s.fixtures;
  in.hypotheses = &s.hypotheses;
  in.openings = &s.openings;
  in.surfaces = &file;
  const auto map = assemble_map(in, Params{});
  const auto& top = map.objects[std::size_t(map.find("counter_top_0"))];
  EXPECT_NE(top.evidence.find("surface 0 of the scans (2 scans)"), std::string::npos);
  EXPECT_NEAR(top.extents.x(), 0.6, 1e-6);
  EXPECT_NEAR(top.extents.y(), 2.0, 1e-6);
  EXPECT_NEAR(top.pose.translation().z() + top.extents.z() / 2, 0.9, 1e-6);
  EXPECT_EQ(top.parent, map.find("kitchenette_0"));
  EXPECT_EQ(of_type(map, ObjectType::Drawer).parent, top.parent);
  const auto& planes_table = map.objects[std::size_t(map.find("table_0"))];
  EXPECT_NE(planes_table.evidence.find("surface 1 of the scans"), std::string::npos);  // the same table, not a second one
  EXPECT_NE(map.objects[std::size_t(map.find("shelf_0"))].evidence.find("surface 2"), std::string::npos);
  EXPECT_NE(map.objects[std::size_t(map.find("table_1"))].evidence.find("surface 3"), std::string::npos);
  EXPECT_NE(map.objects[std::size_t(map.find("shelf_1"))].evidence.find("surface 4"), std::string::npos);
  int horizontal = 0;
  for (const auto& o : map.objects) horizontal += is_horizontal_surface(o.type);
  EXPECT_EQ(horizontal, 5);
}

TEST(AssembleMap, WithoutInputsTheMapSaysWhatIsMissing) {
  Inputs none;
  const auto map = assemble_map(none, Params{});
  EXPECT_TRUE(map.objects.empty());
  EXPECT_EQ(map.missing.size(), 3u);
}

// The map surface a truth counter top is measured against: of those centred over it, the one at
// its height, whatever the order (the last one over it was taken: a surface one scan saw 10 cm
// above a generated kitchen's counter stood for the counter, 2.2 m short).
TEST(MapEvaluation, ATruthSurfaceIsMatchedToTheMapSurfaceAtItsHeight) {
  auto surface = [](const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& extents) {
    MapObject o;
    o.name = name;
    o.type = ObjectType::CounterTop;
    o.pose.translation() = centre;
    o.extents = extents;
    return o;
  };
  const MapObject truth = surface("counter", {2.4, 0.3, 0.88}, {4.65, 0.62, 0.04});
  const MapObject right = surface("counter_top_0", {2.37, 0.31, 0.885}, {0.62, 4.66, 0.03});
  const MapObject high = surface("counter_top_2", {3.5, 0.27, 0.975}, {0.6, 2.45, 0.03});
  const MapObject beside = surface("table_0", {2.6, 3.1, 0.9}, {0.8, 1.2, 0.03});
  EXPECT_EQ(evaluate::surface_over(truth, {&right, &high, &beside}), 0);
  EXPECT_EQ(evaluate::surface_over(truth, {&high, &beside, &right}), 2);
  EXPECT_EQ(evaluate::surface_over(truth, {&beside}), -1);
  const MapObject same_height_smaller = surface("piece", {1.0, 0.3, 0.885}, {0.5, 0.6, 0.03});
  EXPECT_EQ(evaluate::surface_over(truth, {&same_height_smaller, &right}), 1);
}

TEST(SemanticMapFile, WritesAndReadsBackAndRefusesCycles) {
  const auto map = assemble(kitchen());
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("semap_map_test_" + std::to_string(::getpid()) + ".h5");
  auto write = [&](const SemanticMap& m) {
    H5File file = H5File::create(path);
    write_semantic_map(file, m);
    Provenance p;
    p.artifact_type = "map";
    p.schema_version = 1;
    write_provenance(file, p);
    file.close();
  };
  write(map);
  const auto back = read_semantic_map(path);
  ASSERT_EQ(back.objects.size(), map.objects.size());
  for (std::size_t i = 0; i < map.objects.size(); ++i) {
    EXPECT_EQ(back.objects[i].name, map.objects[i].name);
    EXPECT_EQ(back.objects[i].parent, map.objects[i].parent);
    EXPECT_TRUE(back.objects[i].pose.isApprox(map.objects[i].pose));
    EXPECT_EQ(back.objects[i].evidence, map.objects[i].evidence);
  }
  EXPECT_EQ(back.missing, map.missing);
  SemanticMap cycle = map;
  cycle.objects[0].parent = 1;
  cycle.objects[1].parent = 0;
  write(cycle);
  EXPECT_THROW(read_semantic_map(path), InputError);
  std::filesystem::remove(path);
}

TEST(Query, SubclassesAndThePapersThreeQueriesAlsoInProlog) {
  const auto map = assemble(kitchen());
  const auto a = query::answer(map, "StorageConstruct", query::Params{});
  std::set<std::string> kinds;
  for (int i : a.of_class) kinds.insert(to_string(map.objects[std::size_t(i)].type));
  EXPECT_EQ(kinds, (std::set<std::string>{"Drawer", "Oven", "Refrigerator"}));
  EXPECT_TRUE(a.doors_with_several_handles.empty());
  ASSERT_EQ(a.containers_with_handle_and_knob.size(), 1u);  // the oven: its door's handle, the knob above it
  EXPECT_EQ(map.objects[std::size_t(a.containers_with_handle_and_knob[0])].type, ObjectType::Oven);
  ASSERT_EQ(a.surfaces.size(), 2u);
  for (const auto& s : a.surfaces) EXPECT_EQ(s.storage_below, map.objects[std::size_t(s.object)].type == ObjectType::CounterTop);
  EXPECT_THROW(query::is_a(ObjectType::Drawer, "Spaceship"), InputError);
  // The same answers from the OWL file's triples in SWI-Prolog.
  const std::filesystem::path owl = std::filesystem::temp_directory_path() / ("semap_map_test_" + std::to_string(::getpid()) + ".owl");
  testing::write_text(owl, map_export::to_owl(map, "test_kitchen"));
  const auto r = testing::run({"swipl", (testing::source_dir() / "tools/prolog/map_queries.pl").string(), owl.string()});
  std::filesystem::remove(owl);
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  std::string oven_name = map.objects[std::size_t(a.containers_with_handle_and_knob[0])].name;
  EXPECT_NE(r.stdout_text.find("containers_with_handle_and_knob " + oven_name), std::string::npos) << r.stdout_text;
  EXPECT_NE(r.stdout_text.find("surface counter_top_0 CounterTop"), std::string::npos) << r.stdout_text;
  EXPECT_NE(r.stdout_text.find("surface table_0 Table"), std::string::npos) << r.stdout_text;
  EXPECT_EQ(r.stdout_text.find("doors_with_two_or_more_handles"), std::string::npos) << r.stdout_text;
}

}  // namespace
}  // namespace semap::semantic_map
