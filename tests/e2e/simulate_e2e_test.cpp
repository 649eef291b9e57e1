// semap-simulate as a user runs it: a dataset folder with raw scans, truth kept apart and a
// picture; the same seed gives the same bytes; the runner caches a dataset like any artifact.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>

#include "semap/common/hash.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/provenance.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

using testing::bin;
using testing::read_text;
using testing::run;

class SimulateE2E : public testing::TempDirTest {
 protected:
  ProcessResult simulate(const std::string& out, std::uint64_t seed, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {bin("semap-simulate"), "--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string(),
                                     "--seed", std::to_string(seed), "--out", "dataset=" + (dir / out).string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run(argv);
  }
};

TEST_F(SimulateE2E, WritesRawScansTruthAndPicture) {
  const auto r = simulate("ds", 2);
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto ds = dir / "ds";
  for (const char* f : {"scans/scan_000.h5", "scans/scan_002.h5", "truth/scan_000.h5", "truth.json", "topdown.png", "provenance.toml"})
    EXPECT_TRUE(std::filesystem::exists(ds / f)) << f;
  EXPECT_EQ(read_text(ds / "topdown.png").substr(1, 3), "PNG");
  ASSERT_EQ(run({bin("semap-inspect"), (ds / "scans/scan_000.h5").string(), (ds / "truth/scan_000.h5").string()}).exit_code, 0);

  const auto truth = nlohmann::json::parse(read_text(ds / "truth.json"));
  EXPECT_EQ(truth.at("scan_poses").size(), 3u);
  std::set<std::string> types;
  for (const auto& o : truth.at("objects")) types.insert(o.at("type").get<std::string>());
  for (const char* t : {"drawer", "handle", "counter_top", "wall", "floor", "ceiling", "appliance", "table", "shelf"})
    EXPECT_TRUE(types.count(t)) << t;
  EXPECT_GE(truth.at("surfaces").size(), 6u);  // counter top, table, four shelf boards

  // Labels are kept apart, one per point, and name real objects.
  const H5File raw = H5File::open_read(ds / "scans/scan_001.h5");
  const H5File labels = H5File::open_read(ds / "truth/scan_001.h5");
  const auto points = raw.read<float>("/sweeps/2/points");
  const auto objects = labels.read<std::int32_t>("/sweeps/2/object");
  ASSERT_EQ(objects.data.size(), points.dim(0));
  std::size_t labelled = 0;
  for (auto o : objects.data) {
    ASSERT_LT(o, std::int32_t(truth.at("objects").size()));
    labelled += o >= 0;
  }
  // Only cupboard bodies and the shelf frame belong to no object of the truth's types.
  EXPECT_GT(double(labelled), 0.9 * double(objects.data.size()));
  EXPECT_FALSE(raw.exists("/true_pose"));    // truth never in what the pipeline reads
}

TEST_F(SimulateE2E, SameSeedSameBytesOtherSeedOtherKitchen) {
  ASSERT_EQ(simulate("a", 5).exit_code, 0);
  ASSERT_EQ(simulate("b", 5).exit_code, 0);
  ASSERT_EQ(simulate("c", 6).exit_code, 0);
  EXPECT_EQ(content_hash(dir / "a"), content_hash(dir / "b"));
  EXPECT_EQ(read_text(dir / "a/provenance.toml"), read_text(dir / "b/provenance.toml"));
  EXPECT_NE(read_text(dir / "a/truth.json"), read_text(dir / "c/truth.json"));
}

TEST_F(SimulateE2E, RunnerSkipsAnUpToDateDatasetAndRejectsBadConfig) {
  testing::write_text(dir / "p.toml", "[[steps]]\nstage = \"simulate\"\nconfig = \"" +
                                          (testing::source_dir() / "configs/datasets/kitchen-small.toml").string() +
                                          "\"\nout = { dataset = \"ds\" }\n");
  const std::vector<std::string> runner = {bin("semap-run"), (dir / "p.toml").string(), "--out", (dir / "out").string()};
  ASSERT_EQ(run(runner).exit_code, 0);
  const auto r = run(runner);
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.stderr_text.find("up to date, skipped"), std::string::npos) << r.stderr_text;
  const auto bad = simulate("bad", 1, {"--set", "laser_tilt_min_deg=50"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.stderr_text.find("laser_tilt_min_deg is above"), std::string::npos) << bad.stderr_text;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
}

// A planner's poses (the exploration loop): scanned where given; a pose in the furniture or a
// malformed line is bad input naming the file and line, nothing written.
// The PR2's torso lift raises the tilting laser and the head together (issue 31).
TEST_F(SimulateE2E, TheTorsoLiftRaisesTheLaserAndTheHead) {
  ASSERT_EQ(simulate("low", 1, {"--set", "simulate.interactions=0"}).exit_code, 0);
  const auto r = simulate("high", 1, {"--set", "simulate.interactions=0", "--set", "simulate.torso_lift=0.31"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const H5File low = H5File::open_read(dir / "low/scans/scan_000.h5"), high = H5File::open_read(dir / "high/scans/scan_000.h5");
  EXPECT_NEAR(high.read<float>("/sweeps/0/sensor_origin").data[2] - low.read<float>("/sweeps/0/sensor_origin").data[2], 0.31, 1e-5);
  // base_from_camera, row-major: its z translation is element 11.
  EXPECT_NEAR(high.read<double>("/images/0/base_from_camera").data[11] - low.read<double>("/images/0/base_from_camera").data[11], 0.31, 1e-9);
  EXPECT_EQ(simulate("too_high", 1, {"--set", "simulate.torso_lift=0.5"}).exit_code, 2);
}

TEST_F(SimulateE2E, ScansAtThePosesItIsGiven) {
  const auto chosen = simulate("chosen", 1, {"--set", "simulate.interactions=0"});
  ASSERT_EQ(chosen.exit_code, 0) << chosen.stderr_text;
  const auto first = nlohmann::json::parse(read_text(dir / "chosen/truth.json")).at("scan_poses");
  testing::write_text(dir / "poses.txt", "# x y yaw_deg\n" + std::to_string(first[1].at("x").get<double>()) + " " + std::to_string(first[1].at("y").get<double>()) +
                                             " 90\n\n" + std::to_string(first[0].at("x").get<double>()) + " " + std::to_string(first[0].at("y").get<double>()) + " -45\n");
  const auto given = simulate("given", 1, {"--set", "simulate.interactions=0", "--in", "poses=" + (dir / "poses.txt").string()});
  ASSERT_EQ(given.exit_code, 0) << given.stderr_text;
  const auto poses = nlohmann::json::parse(read_text(dir / "given/truth.json")).at("scan_poses");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_NEAR(poses[0].at("x").get<double>(), first[1].at("x").get<double>(), 1e-5);
  EXPECT_NEAR(poses[0].at("yaw").get<double>(), M_PI / 2, 1e-9);
  EXPECT_NEAR(poses[1].at("y").get<double>(), first[0].at("y").get<double>(), 1e-5);
  for (const auto& [text, says] : std::vector<std::pair<std::string, std::string>>{{"0.05 0.05 0\n", "line 1: the robot does not fit"},
                                                                                  {"1.0 2.0\n", "line 1 is not"}}) {
    testing::write_text(dir / "bad.txt", text);
    const auto r = simulate("bad", 1, {"--in", "poses=" + (dir / "bad.txt").string()});
    EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find("bad.txt: " + says), std::string::npos) << r.stderr_text;
    EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  }
}

}  // namespace
}  // namespace semap
