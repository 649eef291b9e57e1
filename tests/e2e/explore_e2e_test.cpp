// The exploration loop as a user runs it: semap-explore on the small generated kitchen with
// every strategy for three scans; what the summary says about each scan, that the scans are
// kept and a rerun resumes with the same result, and bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <set>

#include "semap/common/hdf5.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::bin;
using testing::run;

std::vector<std::string> explore_command(const fs::path& out, const std::vector<std::string>& sets) {
  const fs::path source = testing::source_dir();
  std::vector<std::string> argv = {bin("semap-explore").string(), "--config", (source / "configs/quickstart.toml").string(),
                                   "--in", "stages_config=" + (source / "configs/quickstart.toml").string(),
                                   "--in", "simulate_config=" + (source / "configs/datasets/kitchen-small.toml").string(),
                                   "--out", "work=" + (out / "work").string(), "--out", "summary=" + (out / "summary.json").string(),
                                   "--out", "picture=" + (out / "coverage.png").string(), "--set", "explore.runs=1", "--set", "explore.max_scans=3"};
  for (const auto& s : sets) argv.push_back("--set"), argv.push_back(s);
  return argv;
}

// One run of every strategy (about 30 s). One test holds every check of it: ctest runs each
// test in its own process.
const fs::path& explored() {
  static const fs::path out = [] {
    const fs::path d = testing::process_run_dir("explore_e2e");
    const auto r = run(explore_command(d, {}));
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    return d;
  }();
  return out;
}

TEST(ExploreE2E, EveryStrategyDrivesScansGainsCoverageAndResumes) {
  const json summary = json::parse(testing::read_text(explored() / "summary.json"));
  ASSERT_EQ(summary.at("strategies").size(), 4u);
  EXPECT_GT(summary.at("observable_patches").get<int>(), 1000);
  // Runs are timed on the surfaces up to the fringe band's top; the ceiling is seen but left out.
  EXPECT_LT(summary.at("observable_patches_up_to_max_height").get<int>(), summary.at("observable_patches").get<int>());
  EXPECT_GT(summary.at("observable_patches_up_to_max_height").get<int>(), summary.at("observable_patches").get<int>() / 2);
  std::set<std::string> first_poses;
  for (const auto& [name, strategy] : summary.at("strategies").items()) {
    SCOPED_TRACE(name);
    const auto& run0 = strategy.at("runs").at(0);
    first_poses.insert(run0.at("first_pose").dump());
    const auto& scans = run0.at("scans");
    ASSERT_GE(scans.size(), 2u) << run0.at("stop");
    EXPECT_GT(scans.back().at("coverage").get<double>(), scans.front().at("coverage").get<double>());
    EXPECT_GT(scans.back().at("coverage_all_surfaces").get<double>(), scans.front().at("coverage_all_surfaces").get<double>());
    EXPECT_GT(scans.back().at("distance_m").get<double>(), 0.3);  // it drove somewhere
    for (std::size_t i = 1; i < scans.size(); ++i) {
      EXPECT_TRUE(scans[i].at("registered").get<bool>());
      EXPECT_LT(scans[i].at("error_cm").get<double>(), 5.0);
      EXPECT_GE(scans[i].at("distance_m").get<double>(), scans[i - 1].at("distance_m").get<double>());
      EXPECT_NE(scans[i].at("pose").dump(), scans[i - 1].at("pose").dump());
    }
  }
  EXPECT_EQ(first_poses.size(), 1u);
  EXPECT_TRUE(fs::exists(explored() / "coverage.png"));

  // Every scan is kept, and a rerun resumes (here: finds everything done) to the same summary.
  const fs::path scan = explored() / "work/nbv/run_0/scan_002";
  for (const char* kept : {"pose.txt", "scan/dataset/scans/scan_001.h5", "scan/preprocessed", "map/registration/poses.h5", "map/octree/map.ot",
                           "map/octree/views.h5", "map/octree/views.png", "map/dataset/scans/scan_000.h5", "map/dataset/path.h5", "map/slam/poses.h5"})
    EXPECT_TRUE(fs::exists(scan / kept)) << kept;
  // Registration started from semap-slam's estimate of the drive, not the scans' own odometry.
  EXPECT_EQ(H5File::open_read(scan / "map/registration/poses.h5").read<double>("/odometry").data,
            H5File::open_read(scan / "map/slam/poses.h5").read<double>("/map_from_scan").data);
  const std::string before = testing::read_text(explored() / "summary.json");
  const auto r = run(explore_command(explored(), {}));
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(testing::read_text(explored() / "summary.json"), before);
  // Nothing was computed again.
  for (const char* manifest : {"scan/manifest.json", "map/manifest.json"}) {
    const json steps = json::parse(testing::read_text(scan / manifest)).at("steps");  // a copy: the loop must not read a freed temporary
    for (const auto& step : steps) EXPECT_EQ(step.at("status"), "skipped") << manifest;
  }
}

class ExploreDeterminism : public testing::TempDirTest {};

// The loop from scratch twice with the same seed and threads: the same summary byte for byte; at
// one thread the same poses chosen, coverage and errors within 1 % (parallel sums may move the
// last digits of what the stages measure).
TEST_F(ExploreDeterminism, TheSameSeedAndThreadsGiveTheSameSummaryAndOneThreadTheSameScans) {
  auto explore = [&](const std::string& name, int threads) {
    auto argv = explore_command(dir / name, {"explore.strategies=nbv", "explore.max_scans=2"});
    argv.insert(argv.end(), {"--threads", std::to_string(threads)});
    const auto r = run(argv);
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    return testing::read_text(dir / name / "summary.json");
  };
  const std::string first = explore("first", 2);
  EXPECT_EQ(explore("again", 2), first);
  const auto a = json::parse(first).at("strategies").at("nbv").at("runs").at(0).at("scans");
  const auto b = json::parse(explore("one_thread", 1)).at("strategies").at("nbv").at("runs").at(0).at("scans");
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(i);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(a[i].at("pose")[k].get<double>(), b[i].at("pose")[k].get<double>(), 1e-6);
    EXPECT_NEAR(a[i].at("coverage").get<double>(), b[i].at("coverage").get<double>(), 0.01 * a[i].at("coverage").get<double>());
    EXPECT_NEAR(a[i].at("error_cm").get<double>(), b[i].at("error_cm").get<double>(), 0.05);
  }
}

class ExploreBadInput : public testing::TempDirTest {};

TEST_F(ExploreBadInput, AnUnknownStrategyOrAMissingConfigIsRefusedWithNothingWritten) {
  auto r = run(explore_command(dir, {"explore.strategies=nbv,spiral"}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.stderr_text.find("explore.strategies"), std::string::npos) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("spiral"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  auto argv = explore_command(dir, {});
  for (auto& a : argv)
    if (a.rfind("simulate_config=", 0) == 0) a = "simulate_config=" + (dir / "missing.toml").string();
  r = run(argv);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.stderr_text.find("missing.toml"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
}

}  // namespace
}  // namespace semap
