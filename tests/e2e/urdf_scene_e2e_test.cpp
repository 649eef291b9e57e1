// pipelines/urdf_scene.toml as a user runs it on a URDF scene nobody here wrote (issue 31): a
// generated kitchen written out as URDF, a scene whose mesh is missing, and the IAI apartment of
// another lab, each to the end with its report.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "semap/common/image.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::bin;
using testing::read_text;
using testing::run;

class UrdfSceneE2E : public testing::TempDirTest {
 protected:
  ProcessResult run_scene(const fs::path& urdf, const std::string& out, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {bin("semap-run").string(), (testing::source_dir() / "pipelines/urdf_scene.toml").string(), "--dataset",
                                     urdf.string(), "--out", (dir / out).string(), "--threads", "2"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run(argv);
  }
};

// A generated kitchen through the URDF path, its handles and knobs meshes (OBJ files beside its
// scene.urdf): the whole job ends, and the map finds its fronts and handles.
TEST_F(UrdfSceneE2E, AGeneratedKitchenWrittenAsUrdfRunsTheWholeJob) {
  const auto sim = run({bin("semap-simulate").string(), "--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string(),
                        "--seed", "2", "--set", "simulate.interactions=0", "--set", "simulate.mesh_fixtures=true", "--out",
                        "dataset=" + (dir / "generated").string()});
  ASSERT_EQ(sim.exit_code, 0) << sim.stderr_text;
  const auto r = run_scene(dir / "generated/scene.urdf", "run", {"--set", "simulate.scan_poses=6"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_TRUE(fs::exists(dir / "generated/meshes"));
  EXPECT_TRUE(fs::exists(dir / "run/report.html"));
  EXPECT_TRUE(json::parse(read_text(dir / "run/report.json")).at("missing").empty());
  const json map = json::parse(read_text(dir / "run/map/evaluation.json"));
  EXPECT_GT(map.at("containers").at("matched").get<int>(), 0);
  EXPECT_EQ(map.at("containers").at("type_right"), map.at("containers").at("type_known"));
  EXPECT_GT(map.at("handles").at("in_map").get<int>(), 0);
  // Its four wall boards are its room: no second room around it, and the top-down picture shows
  // the furniture from under its ceiling (with a second room's higher walls it showed the
  // ceiling's inside, all white).
  const json truth = json::parse(read_text(dir / "run/scene/truth.json"));
  for (const auto& object : truth.at("objects"))
    EXPECT_EQ(object.at("id").get<std::string>().rfind("room_wall", 0), std::string::npos);
  const std::string png = read_text(dir / "run/scene/topdown.png");
  const Image topdown = decode_png(std::vector<std::uint8_t>(png.begin(), png.end()), "topdown.png");
  std::size_t white = 0;
  for (int v = 0; v < topdown.height; ++v)
    for (int u = 0; u < topdown.width; ++u)
      white += topdown.at(u, v)[0] > 245 && topdown.at(u, v)[1] > 245 && topdown.at(u, v)[2] > 245;
  EXPECT_LT(double(white), 0.5 * topdown.width * topdown.height);
}

// A mesh the URDF names but that is not there: one line naming the link and the mesh, the report
// written with the failed step; asked to skip such visuals, the dataset lists it.
TEST_F(UrdfSceneE2E, AMissingMeshIsOneLineOrWithTheOptionAListedSkip) {
  testing::write_text(dir / "scene.urdf",
                      "<robot name=\"s\"><link name=\"room\"><visual><origin xyz=\"0 0 0.45\"/><geometry><box size=\"0.6 1.2 0.9\"/>"
                      "</geometry></visual></link><link name=\"lamp\"><visual><geometry><mesh filename=\"package://nowhere/lamp.dae\"/>"
                      "</geometry></visual></link><joint name=\"j\" type=\"fixed\"><parent link=\"room\"/><child link=\"lamp\"/></joint></robot>");
  const auto refused = run_scene(dir / "scene.urdf", "refused");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.stderr_text.find("link lamp: mesh package://nowhere/lamp.dae: package nowhere not found"), std::string::npos)
      << refused.stderr_text;
  EXPECT_TRUE(fs::exists(dir / "refused/report.html"));
  // The package found (a folder of its name above the file), its file not.
  testing::write_text(dir / "nowhere/package.xml", "<package><name>nowhere</name></package>");
  fs::rename(dir / "scene.urdf", dir / "nowhere/scene.urdf");
  const auto missing = run_scene(dir / "nowhere/scene.urdf", "missing", {"--until", "simulate"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.stderr_text.find("link lamp: mesh package://nowhere/lamp.dae not found"), std::string::npos) << missing.stderr_text;
  const auto skipped = run_scene(dir / "nowhere/scene.urdf", "skipped", {"--until", "simulate", "--set", "simulate.skip_missing_meshes=true"});
  ASSERT_EQ(skipped.exit_code, 0) << skipped.stderr_text;
  const json truth = json::parse(read_text(dir / "skipped/scene/truth.json"));
  ASSERT_EQ(truth.at("skipped_visuals").size(), 1u);
  EXPECT_EQ(truth.at("skipped_visuals")[0].at("link"), "lamp");
  EXPECT_NE(read_text(dir / "skipped/scene/notes.md").find("package://nowhere/lamp.dae"), std::string::npos);
}

// The IAI apartment (code-iai/iai_maps): another lab's flat with Collada meshes and mesh
// handles, two meshes missing from its snapshot. The whole job ends; the report lists what was
// skipped and what was not opened, and Chromium renders it.
TEST_F(UrdfSceneE2E, TheIaiApartmentRunsToTheEndAndItsReportRenders) {
  const fs::path urdf = testing::mirror_file("code-iai/iai_maps/4d00cf3adcb89767d5992039af4b3a1afaf808f2/iai_apartment/urdf/apartment.urdf");
  if (urdf.empty()) GTEST_SKIP() << "real-data mirror not found";
  const auto r = run_scene(urdf, "apartment", {"--set", "simulate.skip_missing_meshes=true"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const json truth = json::parse(read_text(dir / "apartment/scene/truth.json"));
  std::map<std::string, int> count;
  for (const auto& o : truth.at("objects")) ++count[o.at("type").get<std::string>()];
  EXPECT_EQ(count["drawer"], 23);
  EXPECT_EQ(count["door"], 11);
  EXPECT_EQ(count["handle"], 27);
  EXPECT_EQ(truth.at("skipped_visuals").size(), 2u);
  EXPECT_GT(truth.at("interactions").size(), 20u);
  // What no scan saw is listed as unobservable, never as missed; whatever was found was observable.
  const json handles = json::parse(read_text(dir / "apartment/interpretation/evaluation.json")).at("handles");
  EXPECT_FALSE(handles.at("unobservable").empty());
  EXPECT_EQ(handles.at("observable_matched"), handles.at("matched"));
  EXPECT_EQ(handles.at("observable").get<std::size_t>() + handles.at("unobservable").size(), 27u);
  for (const auto& id : handles.at("missed"))
    EXPECT_EQ(std::find(handles.at("unobservable").begin(), handles.at("unobservable").end(), id), handles.at("unobservable").end()) << id;
  const std::string html = read_text(dir / "apartment/report.html");
  EXPECT_NE(html.find("package://iai_apartment/meshes/cabinet01/oven.dae"), std::string::npos);
  EXPECT_NE(html.find("no handle to pull"), std::string::npos);
  const auto shot = dir / "apartment.png";
  const auto chromium = run({"timeout", "120", "chromium", "--headless", "--no-sandbox", "--disable-gpu", "--user-data-dir=" + (dir / "chromium").string(),
                             "--enable-logging=stderr", "--window-size=1200,4000", "--screenshot=" + shot.string(),
                             "file://" + fs::absolute(dir / "apartment/report.html").string()});
  EXPECT_EQ(chromium.exit_code, 0) << chromium.stderr_text;
  EXPECT_EQ(chromium.stderr_text.find("Failed to load resource"), std::string::npos) << chromium.stderr_text;
  ASSERT_TRUE(fs::exists(shot));
  EXPECT_GT(fs::file_size(shot), 10000u);
}

}  // namespace
}  // namespace semap
