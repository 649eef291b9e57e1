// The semantic map and the octree as a user makes them: the small generated kitchen through the
// whole job (tests/pipelines/small_map.toml), the map's exports read by real clients (rapper,
// SWI-Prolog's semweb, check_urdf, semap-simulate loading the URDF back as a scene), the
// octree read back by OctoMap and against OctoMap's own insertion, and bad inputs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include "occupancy.hpp"
#include "semap/common/hash.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/image.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/pointcloud.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::bin;
using testing::run;

// One run of the small job, shared by the tests of this file (7 s), removed at exit.
const fs::path& small_run() {
  static const fs::path out = [] {
    const fs::path d = testing::process_run_dir("map_e2e");
    const auto r = run({bin("semap-run"), (testing::source_dir() / "tests/pipelines/small_map.toml").string(), "--out", d.string()});
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    return d;
  }();
  return out;
}

std::set<std::string> names(const json& list) {
  std::set<std::string> out;
  for (const auto& x : list) out.insert(x.get<std::string>());
  return out;
}

class MapE2E : public testing::TempDirTest {};

// The small job's horizontal surfaces (Trevor et al.), merged over its three sparse scans: the
// table and the counter top each in one piece at its height.
TEST_F(MapE2E, TheTableAndTheCounterTopAreOneSurfaceEachAtTheirHeights) {
  const json m = json::parse(testing::read_text(small_run() / "surfaces/evaluation.json"));
  int checked = 0;
  for (const auto& t : m.at("per_truth_surface"))
    if (t.at("type") == "counter_top" || t.at("type") == "table") {
      ++checked;
      EXPECT_TRUE(t.at("one_piece").get<bool>()) << t.dump();
      EXPECT_LT(std::abs(t.at("height_error_cm").get<double>()), 1.0) << t.dump();
      EXPECT_GT(t.at("iou").get<double>(), t.at("type") == "table" ? 0.85 : 0.5) << t.dump();  // the counter is half seen from 3 poses
    }
  EXPECT_EQ(checked, 2);
  // They join the map: its counter top and table are the planes' and the scans' surface at once.
  const json map = json::parse(testing::read_text(small_run() / "map/map.json"));
  int confirmed = 0;
  for (const auto& o : map.at("objects"))
    if (o.at("type") == "CounterTop" || o.at("type") == "Table") confirmed += o.at("evidence").get<std::string>().find("of the scans") != std::string::npos;
  EXPECT_GE(confirmed, 2);
  EXPECT_TRUE(fs::exists(small_run() / "surfaces/surfaces.png"));
  EXPECT_TRUE(fs::exists(small_run() / "surfaces/clouds/surface_000.pcd"));
  // The same scans, one thread: the same bytes.
  const auto r = run({bin("semap-surfaces").string(), "--in", "clouds=" + (small_run() / "preprocessed_scans").string(), "--in",
                      "poses=" + (small_run() / "registration/poses.h5").string(), "--out", "surfaces=" + (dir / "one.h5").string(), "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto two = run({bin("semap-surfaces").string(), "--in", "clouds=" + (small_run() / "preprocessed_scans").string(), "--in",
                        "poses=" + (small_run() / "registration/poses.h5").string(), "--out", "surfaces=" + (dir / "two.h5").string(), "--threads", "2"});
  ASSERT_EQ(two.exit_code, 0) << two.stderr_text;
  const auto dump = [&](const fs::path& f) { return run({"h5dump", "-d", "/height", "-d", "/hull", "-d", "/scans", f.string()}).stdout_text; };
  EXPECT_EQ(dump(dir / "one.h5").substr(dump(dir / "one.h5").find("DATASET")), dump(dir / "two.h5").substr(dump(dir / "two.h5").find("DATASET")));
  // Scans without their poses: refused, nothing written.
  const auto bad = run({bin("semap-surfaces").string(), "--in", "clouds=" + (small_run() / "preprocessed_scans").string(), "--out",
                        "surfaces=" + (dir / "bad.h5").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.stderr_text.find("poses"), std::string::npos) << bad.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "bad.h5"));
}

// The surfaces do not hang on the RANSAC draws: at seeds 0 to 5 the small job's table is one
// surface every time, and its counter top in at least 5 of 6 (measured: 6 and 6; before local
// draws and level refits, 4 and 3 of 6 on these scans).
TEST_F(MapE2E, TheTableIsOneSurfaceWhateverTheSeed) {
  int tables = 0, counters = 0;
  for (int seed = 0; seed < 6; ++seed) {
    const fs::path out = dir / ("seed" + std::to_string(seed));
    const auto r =
        run({bin("semap-surfaces").string(), "--config", (testing::source_dir() / "configs/quickstart.toml").string(),
             "--set", "surfaces.min_points=200", "--in", "clouds=" + (small_run() / "preprocessed_scans").string(),
             "--in", "poses=" + (small_run() / "registration/poses.h5").string(), "--out",
             "surfaces=" + (out / "surfaces.h5").string(), "--seed", std::to_string(seed)});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    const auto e = run({bin("semap-evaluate").string(), "--in", "dataset=" + (small_run() / "kitchen-small").string(),
                        "--in", "poses=" + (small_run() / "registration/poses.h5").string(), "--in",
                        "surfaces=" + (out / "surfaces.h5").string(), "--out", "metrics=" + (out / "e.json").string(),
                        "--out", "report=" + (out / "e.md").string()});
    ASSERT_EQ(e.exit_code, 0) << e.stderr_text;
    const json evaluation = json::parse(testing::read_text(out / "e.json"));
    for (const auto& t : evaluation.at("per_truth_surface")) {
      const bool whole = t.at("one_piece").get<bool>() && t.at("iou").get<double>() > 0.5;
      tables += t.at("type") == "table" && whole;
      counters += t.at("type") == "counter_top" && whole;
    }
  }
  EXPECT_EQ(tables, 6);
  EXPECT_GE(counters, 5);
}

// A scan of nothing but the floor: said so, a valid output with no surface.
TEST_F(MapE2E, AScanOfOnlyTheFloorGivesAnEmptyValidSurfacesOutput) {
  PointCloud floor;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) floor.points.emplace_back(0.05f * float(i), 0.05f * float(j), 0.001f * float((i * 7 + j * 3) % 5));
  floor.width = std::uint32_t(floor.points.size());
  testing::write_text(dir / "floor.pcd", encode_pcd(floor, PcdFormat::Binary));
  const auto r = run({bin("semap-surfaces").string(), "--in", "cloud=" + (dir / "floor.pcd").string(), "--out", "surfaces=" + (dir / "floor.h5").string(),
                      "--out", "picture=" + (dir / "floor.png").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("no horizontal surface between 0.3 and 2.2 m"), std::string::npos) << r.stderr_text;
  const H5File out = H5File::open_read(dir / "floor.h5");
  EXPECT_EQ(out.read<double>("/height").data.size(), 0u);
  EXPECT_TRUE(fs::exists(dir / "floor.png"));
}

// Feature SLAM over the small kitchen's drive: the trajectory within 2 cm of the truth, a
// fraction of the odometry's error, and the surfaces placed with its poses as with registration's.
TEST_F(MapE2E, SlamKeepsTheDriveOnItsWallsAndItsPosesPlaceTheSurfaces) {
  const json m = json::parse(testing::read_text(small_run() / "slam/evaluation.json"));
  EXPECT_EQ(m.at("mode"), "lines");
  EXPECT_GE(m.at("landmarks").get<int>(), 3);
  EXPECT_LT(m.at("slam").at("rms_cm").get<double>(), 2.0) << m.dump();
  EXPECT_LT(m.at("slam").at("rms_cm").get<double>(), m.at("odometry").at("rms_cm").get<double>() / 3) << m.dump();
  EXPECT_LT(m.at("slam_at_scans").at("worst_deg").get<double>(), 0.5) << m.dump();
  const json s = json::parse(testing::read_text(small_run() / "surfaces_slam/evaluation.json"));
  int checked = 0;
  for (const auto& t : s.at("per_truth_surface"))
    if (t.at("type") == "counter_top" || t.at("type") == "table") {
      ++checked;
      EXPECT_TRUE(t.at("one_piece").get<bool>()) << t.dump();
      EXPECT_LT(std::abs(t.at("height_error_cm").get<double>()), 1.0) << t.dump();
    }
  EXPECT_EQ(checked, 2);
  EXPECT_TRUE(fs::exists(small_run() / "slam/slam.png"));
  // One thread or two: the same trajectory.
  const fs::path dataset = small_run() / "kitchen-small";
  auto slam = [&](const fs::path& data, const fs::path& out, const std::string& threads) {
    return run({bin("semap-slam").string(), "--in", "dataset=" + data.string(), "--out", "poses=" + out.string(), "--threads", threads});
  };
  ASSERT_EQ(slam(dataset, dir / "one.h5", "1").exit_code, 0);
  ASSERT_EQ(slam(dataset, dir / "two.h5", "2").exit_code, 0);
  const auto dump = [&](const fs::path& f) {
    const std::string text = run({"h5dump", "-d", "/trajectory", "-d", "/landmarks/line", f.string()}).stdout_text;
    return text.substr(text.find("DATASET"));
  };
  EXPECT_EQ(dump(dir / "one.h5"), dump(dir / "two.h5"));
  // A dataset without its drive: refused in one line naming path.h5, nothing written.
  fs::create_directories(dir / "no_drive");
  const auto bad = slam(dir / "no_drive", dir / "bad.h5", "2");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.stderr_text.find("path.h5"), std::string::npos) << bad.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "bad.h5"));
  // A base laser that saw nothing: the odometry alone, said so, a valid output.
  fs::create_directories(dir / "blind");
  {
    const H5File in = H5File::open_read(dataset / "path.h5");
    H5File out = H5File::create(dir / "blind" / "path.h5");
    out.set_attribute("/", "artifact_type", std::string("laser_path"));
    out.set_attribute("/", "schema_version", std::int64_t(1));
    const auto odometry = in.read<double>("/odometry");
    out.write("/odometry", odometry.data, odometry.dims);
    auto ranges = in.read<float>("/ranges");
    std::fill(ranges.data.begin(), ranges.data.end(), NAN);
    out.write("/ranges", ranges.data, ranges.dims);
    for (const std::string a : {"angle_min_rad", "angle_increment_rad", "range_max_m"}) out.set_attribute("/ranges", a, in.real_attribute("/ranges", a));
    const auto scans = in.read<std::int64_t>("/scan_sample");
    out.write("/scan_sample", scans.data, scans.dims);
    const auto laser = in.read<double>("/laser_in_base");
    out.write("/laser_in_base", laser.data, laser.dims);
    out.close();
  }
  const auto blind = slam(dir / "blind", dir / "blind.h5", "2");
  ASSERT_EQ(blind.exit_code, 0) << blind.stderr_text;
  EXPECT_NE(blind.stderr_text.find("odometry alone"), std::string::npos) << blind.stderr_text;
  const H5File result = H5File::open_read(dir / "blind.h5");
  EXPECT_EQ(result.string_attribute("/", "mode"), "odometry");
  EXPECT_EQ(result.read<double>("/trajectory").data, H5File::open_read(dataset / "path.h5").read<double>("/odometry").data);
}

// The run's report: one self-contained HTML file with every step's pictures and evaluations, the
// papers' figures and the timings, rendered by a real browser (headless Chromium) with its
// images loaded; the screenshot is kept in the build folder (test-artifacts/report.png).
TEST_F(MapE2E, TheRunsReportRendersInChromiumWithItsPicturesAndFigures) {
  const fs::path report = small_run() / "report.html";
  ASSERT_TRUE(fs::exists(report));
  const std::string html = testing::read_text(report);
  for (const std::string section : {"id=\"papers\"", "id=\"timings\"", "id=\"step-evaluate_registration\"", "id=\"step-slam\"", "id=\"step-fronts\"", "id=\"step-evaluate_map\""})
    EXPECT_NE(html.find(section), std::string::npos) << section;
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);  // nothing fetched from elsewhere
  std::size_t images = 0;
  for (std::size_t at = 0; (at = html.find("data:image/png;base64,", at)) != std::string::npos; ++at) ++images;
  EXPECT_GE(images, 6u);
  const json summary = json::parse(testing::read_text(small_run() / "report.json"));
  EXPECT_EQ(summary.at("figures").at("handles_truth").get<int>(), json::parse(testing::read_text(small_run() / "interpretation/evaluation.json")).at("handles").at("truth").get<int>());
  EXPECT_TRUE(summary.at("figures").contains("slam_rms_cm"));
  EXPECT_TRUE(summary.at("figures").contains("registration_seconds"));
  EXPECT_FALSE(summary.at("slowest_step").get<std::string>().empty());
  EXPECT_TRUE(summary.at("missing").empty());

  const fs::path artifacts = fs::path(SEMAP_BIN_DIR).parent_path() / "test-artifacts";
  fs::create_directories(artifacts);
  // How many pixels of the page are not white background, as Chromium draws it (the window
  // taller than the page: its last rows are background, else the page was cut).
  auto render = [&](const fs::path& page, const fs::path& shot) {
    fs::remove(shot);
    const auto r = run({"timeout", "120", "chromium", "--headless", "--no-sandbox", "--disable-gpu", "--user-data-dir=" + (dir / "chromium").string(),
                        "--enable-logging=stderr", "--hide-scrollbars", "--window-size=1200,20000", "--screenshot=" + shot.string(), "file://" + fs::absolute(page).string()});
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    EXPECT_EQ(r.stderr_text.find("Failed to load resource"), std::string::npos) << r.stderr_text;
    EXPECT_EQ(r.stderr_text.find("Uncaught"), std::string::npos) << r.stderr_text;
    if (!fs::exists(shot)) return std::size_t(0);
    const std::string bytes = testing::read_text(shot);
    const Image image = decode_png(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), shot.string());
    std::size_t coloured = 0, coloured_at_bottom = 0;
    const std::size_t bottom = image.rgb.size() - std::min<std::size_t>(image.rgb.size(), std::size_t(image.width) * 3 * 100);
    for (std::size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
      const bool drawn = image.rgb[i] < 200 || image.rgb[i + 1] < 200 || image.rgb[i + 2] < 200;
      coloured += drawn;
      coloured_at_bottom += drawn && i >= bottom;
    }
    EXPECT_EQ(coloured_at_bottom, 0u) << page << " is taller than the window";
    return coloured;
  };
  const std::size_t with_pictures = render(report, artifacts / "report.png");
  // The same page without its figures: the pictures drew (a broken image is an icon and its
  // alternative text).
  std::string stripped = html;
  for (std::size_t at; (at = stripped.find("<figure>")) != std::string::npos;) stripped.erase(at, stripped.find("</figure>", at) + 9 - at);
  testing::write_text(dir / "stripped.html", stripped);
  const std::size_t text_only = render(dir / "stripped.html", dir / "stripped.png");
  EXPECT_GT(double(with_pictures), 1.3 * double(text_only)) << with_pictures << " against " << text_only;
}

// The same pipeline over two datasets, once by semap-run and once as the Snakefile it exports,
// run by Debian's snakemake with two jobs at a time: the same artifacts, byte for byte.
TEST_F(MapE2E, TheExportedSnakefileMakesTheSameArtifactsAsSemapRun) {
  const fs::path pipeline = testing::source_dir() / "tests/pipelines/snakemake_small.toml";
  const fs::path a = small_run() / "kitchen-small", b = dir / "kitchen-small-2";
  auto r = run({bin("semap-simulate").string(), "--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string(), "--seed", "2",
                "--out", "dataset=" + b.string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const auto& [name, dataset] : {std::pair{"a", a}, std::pair{"b", b}}) {
    r = run({bin("semap-run").string(), pipeline.string(), "--dataset", dataset.string(), "--out", (dir / "semap" / name).string(), "--threads", "2"});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  }
  r = run({bin("semap-run").string(), pipeline.string(), "--export-snakemake", (dir / "Snakefile").string(), "--threads", "2", "--out", (dir / "snake").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  testing::write_text(dir / "runs.json", json{{"runs", {{"a", a.string()}, {"b", b.string()}}}}.dump());
  r = run({"snakemake", "-s", (dir / "Snakefile").string(), "-j", "2", "--configfile", (dir / "runs.json").string(), "--directory", dir.string(), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.stdout_text << r.stderr_text;
  int compared = 0;
  for (const std::string name : {"a", "b"})
    for (const std::string output : {"colourised", "preprocessed_scans", "registration/poses.h5", "registration/map.pcd", "registration/evaluation.json"}) {
      const fs::path mine = dir / "semap" / name / output, theirs = dir / "snake" / name / output;
      ASSERT_TRUE(fs::exists(theirs)) << theirs;
      EXPECT_EQ(content_hash(mine), content_hash(theirs)) << output << " of run " << name;
      ++compared;
    }
  EXPECT_EQ(compared, 10);
  // The two datasets differ, so their runs do.
  EXPECT_NE(content_hash(dir / "snake/a/registration/poses.h5"), content_hash(dir / "snake/b/registration/poses.h5"));
}

TEST_F(MapE2E, OpenedFrontsBecomeContainersWithTheirJoints) {
  const json map = json::parse(testing::read_text(small_run() / "map/map.json"));
  const auto handle_pulled =
      H5File::open_read(small_run() / "interaction/articulation.h5").read<std::int32_t>("/in_map/handle").data;
  std::map<std::string, json> by_name;
  for (const auto& o : map.at("objects")) by_name[o.at("name")] = o;
  int containers = 0, opened = 0;
  std::vector<std::string> not_opened;  // their fronts
  for (const auto& [name, o] : by_name) {
    const std::string type = o.at("type");
    if (type != "Drawer" && type != "Cupboard" && type != "Oven" && type != "Dishwasher" && type != "Refrigerator") continue;
    ++containers;
    // Every container has its front as a part, the front its handle; a drawer slides out with
    // its front, a door turns on its cupboard.
    std::string front;
    for (const auto& p : o.at("parts"))
      if (by_name.at(p.get<std::string>()).at("type") == "Door") front = p;
    ASSERT_FALSE(front.empty()) << name;
    bool handle = false;
    for (const auto& p : by_name.at(front).at("parts")) handle |= by_name.at(p.get<std::string>()).at("type") == "Handle";
    // A front opened whose bar the map lacks (this sparse preset misses a few) is resolved from
    // the opening alone: semap-interact records no handle for it.
    const std::string evidence = o.at("evidence");
    const auto at = evidence.find("interaction_");
    const bool resolved_without_handle =
        at != std::string::npos && handle_pulled.at(std::size_t(std::stoi(evidence.substr(at + 12, 3)))) < 0;
    EXPECT_TRUE(handle || resolved_without_handle) << front;
    const json& joint = type == "Drawer" ? o.at("joint") : by_name.at(front).at("joint");
    // A front nobody opened has a container by its shape and no joint: none was learned.
    if (o.at("evidence").get<std::string>().find("not opened") != std::string::npos) {
      EXPECT_TRUE(joint.is_null()) << name;
      not_opened.push_back(front);
      continue;
    }
    ++opened;
    EXPECT_EQ(joint.at("type"), type == "Drawer" ? "prismatic" : "revolute") << name;
    EXPECT_GT(joint.at("upper").get<double>(), type == "Drawer" ? 0.2 : 1.0) << name;
  }
  EXPECT_GE(opened, 3);
  // Fronts not opened are listed as missing: their joint and depth are unknown.
  for (const auto& front : not_opened) {
    bool listed = false;
    for (const auto& m : map.at("missing")) listed |= m.get<std::string>().rfind(front + ": not opened", 0) == 0;
    EXPECT_TRUE(listed) << front;
  }
  // The map against the truth, matched by position and size: the opened containers on their
  // truth fronts, of the right type, front extents near it (measured on this sparse preset: 10
  // opened, 9 matched: unit2's 0.90 m drawer was measured 0.39 m wide from its opening, no match
  // for it by size; width 0.3 cm median).
  const json m = json::parse(testing::read_text(small_run() / "map/evaluation.json"));
  EXPECT_GE(m.at("containers").at("matched").get<int>(), opened - 1);
  EXPECT_LE(m.at("containers").at("matched").get<int>(), containers);
  EXPECT_EQ(m.at("containers").at("type_right"), m.at("containers").at("type_known"));
  EXPECT_LT(m.at("containers").at("width_error_cm").at("median").get<double>(), 2.0);
  EXPECT_GE(m.at("handles").at("on_the_right_front").get<int>(), m.at("handles").at("in_map").get<int>() - 1);
}

TEST_F(MapE2E, TheOwlExportParsesWithRapperAndPrologAnswersAsSemapQuery) {
  const fs::path owl = small_run() / "map/map.owl";
  const auto rapper = run({"rapper", "-i", "rdfxml", "-c", owl.string()});
  ASSERT_EQ(rapper.exit_code, 0) << rapper.stderr_text;
  EXPECT_NE(rapper.stderr_text.find("triples"), std::string::npos);
  const std::string text = testing::read_text(owl);
  for (const char* expected : {"&knowrob;Drawer", "&knowrob;Handle", "&knowrob;PrismaticJoint", "&knowrob;SemanticEnvironmentMap", "knowrob:m03",
                               "knowrob:properPhysicalParts", "timepoint_0", "&knowrob;SemanticMapPerception", "knowrob:widthOfObject"})
    EXPECT_NE(text.find(expected), std::string::npos) << expected;
  // The paper's three queries written in Prolog over the loaded triples (tools/prolog).
  const auto prolog = run({"swipl", (testing::source_dir() / "tools/prolog/map_queries.pl").string(), owl.string()});
  ASSERT_EQ(prolog.exit_code, 0) << prolog.stderr_text;
  std::set<std::string> several, knob;
  std::map<std::string, std::string> surface;
  std::istringstream lines(prolog.stdout_text);
  for (std::string kind, name; lines >> kind >> name;) {
    if (kind == "doors_with_two_or_more_handles") several.insert(name);
    if (kind == "containers_with_handle_and_knob") knob.insert(name);
    if (kind == "surface") lines >> surface[name];
  }
  const json answers = json::parse(testing::read_text(small_run() / "map/queries.json"));
  EXPECT_EQ(several, names(answers.at("doors_with_two_or_more_handles")));
  EXPECT_EQ(knob, names(answers.at("containers_with_handle_and_knob")));
  for (const auto& s : answers.at("horizontal_surfaces")) EXPECT_EQ(surface[s.at("surface")], s.at("answer")) << s.at("surface");
}

TEST_F(MapE2E, TheUrdfPassesCheckUrdfAndLoadsBackIntoTheSimulatorWithTheMapsBoxes) {
  const fs::path urdf = small_run() / "map/map.urdf";
  const auto check = run({"check_urdf", urdf.string()});
  ASSERT_EQ(check.exit_code, 0) << check.stdout_text << check.stderr_text;
  EXPECT_NE(check.stdout_text.find("root Link: map"), std::string::npos);
  // Scanned as a scene: every object the simulator keeps has a truth box holding the map's box
  // (a link's fixed parts it does not keep, such as a drawer's handle, join its box), and every
  // drawer and door of the map is a drawer or door there with the same joint.
  const auto sim = run({bin("semap-simulate"), "--in", "scene=" + urdf.string(), "--set", "simulate.scan_poses=2", "--set", "simulate.interactions=0",
                        "--set", "simulate.images=false", "--set", "simulate.drive=false", "--out", "dataset=" + (dir / "rt").string()});
  ASSERT_EQ(sim.exit_code, 0) << sim.stderr_text;
  const json truth = json::parse(testing::read_text(dir / "rt/truth.json"));
  const json map = json::parse(testing::read_text(small_run() / "map/map.json"));
  std::size_t kept = 0, moving = 0;
  for (const auto& o : map.at("objects")) {
    const json* t = nullptr;
    for (const auto& x : truth.at("objects"))
      if (x.at("id") == o.at("name")) t = &x;
    const bool joint = !o.at("joint").is_null() && (o.at("joint").at("type") == "prismatic" || o.at("joint").at("type") == "revolute");
    if (joint) {
      ++moving;
      ASSERT_NE(t, nullptr) << o.at("name");
      ASSERT_FALSE(t->at("joint").is_null()) << o.at("name");
      EXPECT_EQ(t->at("joint").at("type"), o.at("joint").at("type")) << o.at("name");
    }
    if (!t) continue;
    ++kept;
    Eigen::Matrix3d r, tr;
    Eigen::Vector3d c, tc, e, te;
    for (int i = 0; i < 3; ++i) {
      c[i] = o.at("position").at(i);
      tc[i] = t->at("box").at("centre").at(i);
      te[i] = t->at("box").at("extents").at(i);
      for (int j = 0; j < 3; ++j) r(i, j) = o.at("rotation").at(i).at(j), tr(i, j) = t->at("box").at("rotation").at(i).at(j);
    }
    e << o.at("depth").get<double>(), o.at("width").get<double>(), o.at("height").get<double>();
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner = c + r * Eigen::Vector3d((k & 1 ? 0.5 : -0.5) * e.x(), (k & 2 ? 0.5 : -0.5) * e.y(), (k & 4 ? 0.5 : -0.5) * e.z());
      EXPECT_LE(((tr.transpose() * (corner - tc)).cwiseAbs() - te / 2).maxCoeff(), 0.002) << o.at("name") << " corner " << k;
    }
  }
  EXPECT_GT(moving, 2u);
  EXPECT_GT(kept, moving);
  EXPECT_GT(fs::file_size(dir / "rt/scans/scan_000.h5"), 10000u);
}

TEST_F(MapE2E, TheSameInputsGiveTheSameBytes) {
  const fs::path run_dir = small_run();
  for (const char* out : {"a", "b"}) {
    const auto r = run({bin("semap-map"), "--in", "planes=" + (run_dir / "interpretation/planes.h5").string(), "--in",
                        "fixtures=" + (run_dir / "interpretation/fixtures.h5").string(), "--in", "fronts=" + (run_dir / "interaction/fronts.h5").string(),
                        "--in", "articulation=" + (run_dir / "interaction/articulation.h5").string(), "--out", "map=" + (dir / (std::string(out) + ".h5")).string()});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    const auto e = run({bin("semap-export"), "--in", "map=" + (dir / (std::string(out) + ".h5")).string(), "--out", "owl=" + (dir / (std::string(out) + ".owl")).string(),
                        "--out", "urdf=" + (dir / (std::string(out) + ".urdf")).string()});
    ASSERT_EQ(e.exit_code, 0) << e.stderr_text;
  }
  EXPECT_EQ(testing::read_text(dir / "a.h5"), testing::read_text(dir / "b.h5"));
  EXPECT_EQ(testing::read_text(dir / "a.owl"), testing::read_text(dir / "b.owl"));
  EXPECT_EQ(testing::read_text(dir / "a.urdf"), testing::read_text(dir / "b.urdf"));
}

TEST_F(MapE2E, MissingInputsGiveAMapOfWhatIsKnownAndBadOnesOneLine) {
  const fs::path run_dir = small_run();
  // Planes alone: walls, floor and surfaces, and the list of what is not known.
  const auto planes_only = run({bin("semap-map"), "--in", "planes=" + (run_dir / "interpretation/planes.h5").string(), "--out", "map=" + (dir / "p.h5").string()});
  ASSERT_EQ(planes_only.exit_code, 0) << planes_only.stderr_text;
  const auto e = run({bin("semap-export"), "--in", "map=" + (dir / "p.h5").string(), "--out", "json=" + (dir / "p.json").string()});
  ASSERT_EQ(e.exit_code, 0) << e.stderr_text;
  const json p = json::parse(testing::read_text(dir / "p.json"));
  bool said = false;
  for (const auto& line : p.at("missing")) said |= line.get<std::string>().find("no front hypotheses") != std::string::npos;
  EXPECT_TRUE(said);
  for (const auto& o : p.at("objects")) EXPECT_NE(o.at("type"), "Drawer");
  // Bad inputs: exit 2, one line naming the file, nothing written.
  auto bad = [&](const std::vector<std::string>& argv, const std::string& names_file, const fs::path& output) {
    const auto r = run(argv);
    EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find(names_file), std::string::npos) << r.stderr_text;
    EXPECT_FALSE(fs::exists(output));
  };
  bad({bin("semap-map"), "--out", "map=" + (dir / "none.h5").string()}, "nothing to make a map of", dir / "none.h5");
  // An articulation file without the map's datasets (semap-interact run without the map).
  const auto plain = run({bin("semap-interact"), "--in", "dataset=" + (run_dir / "kitchen-small").string(), "--out", "articulation=" + (dir / "plain.h5").string()});
  ASSERT_EQ(plain.exit_code, 0) << plain.stderr_text;
  bad({bin("semap-map"), "--in", "articulation=" + (dir / "plain.h5").string(), "--out", "map=" + (dir / "m.h5").string()}, "plain.h5", dir / "m.h5");
  // Surfaces of one cloud in its own frame (not of the map's scans).
  const auto one_cloud = run({bin("semap-surfaces"), "--in", "cloud=" + (run_dir / "registration/map.pcd").string(), "--out",
                              "surfaces=" + (dir / "one_cloud.h5").string()});
  ASSERT_EQ(one_cloud.exit_code, 0) << one_cloud.stderr_text;
  bad({bin("semap-map"), "--in", "planes=" + (run_dir / "interpretation/planes.h5").string(), "--in", "surfaces=" + (dir / "one_cloud.h5").string(), "--out",
       "map=" + (dir / "s.h5").string()},
      "one_cloud.h5", dir / "s.h5");
  // Planes handed in as the map; an unknown class; an ontology name that is no name.
  bad({bin("semap-export"), "--in", "map=" + (run_dir / "interpretation/planes.h5").string(), "--out", "owl=" + (dir / "x.owl").string()}, "planes.h5",
      dir / "x.owl");
  bad({bin("semap-query"), "--in", "map=" + (run_dir / "map/map.h5").string(), "--set", "query.class=Spaceship", "--out", "table=" + (dir / "q.md").string()},
      "Spaceship", dir / "q.md");
  bad({bin("semap-export"), "--in", "map=" + (run_dir / "map/map.h5").string(), "--set", "export.name=my map", "--out", "owl=" + (dir / "y.owl").string()},
      "export.name", dir / "y.owl");
  // A class query walks the subclasses: StorageConstruct gives every drawer and cupboard.
  const auto q = run({bin("semap-query"), "--in", "map=" + (run_dir / "map/map.h5").string(), "--set", "query.class=StorageConstruct", "--out",
                      "answers=" + (dir / "q.json").string()});
  ASSERT_EQ(q.exit_code, 0) << q.stderr_text;
  const json answers = json::parse(testing::read_text(dir / "q.json"));
  const json map = json::parse(testing::read_text(run_dir / "map/map.json"));
  std::set<std::string> containers;
  for (const auto& o : map.at("objects"))
    if (o.at("type") == "Drawer" || o.at("type") == "Cupboard" || o.at("type") == "Oven" || o.at("type") == "Dishwasher" || o.at("type") == "Refrigerator")
      containers.insert(o.at("name"));
  EXPECT_EQ(names(answers.at("class").at("objects")), containers);
}

TEST_F(MapE2E, TheOctreeReadsBackInOctoMapWithItsOwnInsertionsStatesAndFringe) {
  const fs::path run_dir = small_run();
  auto load = [](const fs::path& path) { return octree::read_octree(path); };
  const auto ours = load(run_dir / "octree/map.ot");
  ASSERT_TRUE(ours);
  EXPECT_DOUBLE_EQ(ours->getResolution(), 0.05);
  const auto r = run({bin("semap-octree"), "--in", "dataset=" + (run_dir / "kitchen-small").string(), "--in", "poses=" + (run_dir / "registration/poses.h5").string(),
                      "--set", "octree.method=octomap", "--out", "octree=" + (dir / "octomap.ot").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto theirs = load(dir / "octomap.ot");
  ASSERT_TRUE(theirs);
  const auto agreement = octree::compare_trees(*ours, *theirs);
  EXPECT_GT(agreement.compared, 100000u);
  EXPECT_EQ(agreement.differing, 0u);
  // Fringe voxels: free, in the height band, beside unknown space; a few scans leave some.
  const H5File labels = H5File::open_read(run_dir / "octree/labels.h5");
  const auto fringe = labels.read<double>("/fringe").data;
  ASSERT_GT(fringe.size(), 0u);
  for (std::size_t i = 0; i < fringe.size(); i += 3) {
    EXPECT_GE(fringe[i + 2], 0.0);
    EXPECT_LE(fringe[i + 2], 2.2);
    const auto* node = ours->search(fringe[i], fringe[i + 1], fringe[i + 2]);
    ASSERT_NE(node, nullptr);
    EXPECT_FALSE(ours->isNodeOccupied(node));
  }
  // Bad input: an absurd resolution, a band upside down, poses of scans the dataset has not.
  for (const auto& set : {std::string("octree.resolution=0"), std::string("octree.min_height=3")}) {
    const auto bad = run({bin("semap-octree"), "--in", "dataset=" + (run_dir / "kitchen-small").string(), "--in", "poses=" + (run_dir / "registration/poses.h5").string(),
                          "--set", set, "--out", "octree=" + (dir / "bad.ot").string()});
    EXPECT_EQ(bad.exit_code, 2) << set << bad.stderr_text;
    EXPECT_FALSE(fs::exists(dir / "bad.ot"));
  }
  // One thread gives the same octree, byte for byte, and the same views.
  const auto one = run({bin("semap-octree"), "--in", "dataset=" + (run_dir / "kitchen-small").string(), "--in", "poses=" + (run_dir / "registration/poses.h5").string(),
                        "--threads", "1", "--out", "octree=" + (dir / "one.ot").string(), "--out", "labels=" + (dir / "one.h5").string()});
  ASSERT_EQ(one.exit_code, 0) << one.stderr_text;
  EXPECT_EQ(testing::read_text(dir / "one.ot"), testing::read_text(run_dir / "octree/map.ot"));
  const auto one_nbv = run({bin("semap-nbv"), "--in", "octree=" + (dir / "one.ot").string(), "--in", "labels=" + (dir / "one.h5").string(), "--threads", "1",
                            "--out", "costmaps=" + (dir / "one_c.h5").string(), "--out", "views=" + (dir / "one_v.h5").string()});
  ASSERT_EQ(one_nbv.exit_code, 0) << one_nbv.stderr_text;
  EXPECT_EQ(H5File::open_read(dir / "one_v.h5").read<double>("/score").data, H5File::open_read(run_dir / "octree/views.h5").read<double>("/score").data);
  // Next best views from it: ranked, their costmaps and pictures written.
  const H5File views = H5File::open_read(run_dir / "octree/views.h5");
  const auto score = views.read<double>("/score").data;
  ASSERT_FALSE(score.empty());
  EXPECT_TRUE(std::is_sorted(score.rbegin(), score.rend()));
  const auto cost = H5File::open_read(run_dir / "octree/costmaps.h5").info("/cost");
  EXPECT_EQ(cost.dims.size(), 3u);
  EXPECT_EQ(cost.dims[0], 8u);
  EXPECT_GT(fs::file_size(run_dir / "octree/views.png"), 1000u);
  EXPECT_GT(fs::file_size(run_dir / "octree/costmaps.png"), 1000u);
  const auto not_octree = run({bin("semap-nbv"), "--in", "octree=" + (run_dir / "octree/labels.h5").string(), "--in", "labels=" + (run_dir / "octree/labels.h5").string(),
                               "--out", "costmaps=" + (dir / "c.h5").string(), "--out", "views=" + (dir / "v.h5").string()});
  EXPECT_EQ(not_octree.exit_code, 2) << not_octree.stderr_text;
  EXPECT_NE(not_octree.stderr_text.find("labels.h5"), std::string::npos) << not_octree.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "v.h5"));
  fs::create_directories(dir / "empty/scans");  // a dataset without the poses' scans
  const auto other = run({bin("semap-octree"), "--in", "dataset=" + (dir / "empty").string(), "--in", "poses=" + (run_dir / "registration/poses.h5").string(),
                          "--out", "octree=" + (dir / "bad.ot").string()});
  EXPECT_EQ(other.exit_code, 2) << other.stderr_text;
  EXPECT_NE(other.stderr_text.find("scan_000.h5"), std::string::npos) << other.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "bad.ot"));
}

}  // namespace
}  // namespace semap
