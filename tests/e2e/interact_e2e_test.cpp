// semap-interact as a user runs it: the real PR2 opening runs of Sturm et al. (every run's joint
// type, the doors' radius and axis across runs), a small simulated kitchen measured by
// semap-evaluate, and bad trajectories.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>

#include "semap/common/hdf5.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using testing::bin;
using testing::run;

class InteractE2E : public testing::TempDirTest {
 protected:
  ProcessResult interact(const std::vector<fs::path>& trajectories, const fs::path& out) {
    std::vector<std::string> argv = {bin("semap-interact")};
    for (const auto& t : trajectories) argv.insert(argv.end(), {"--in", "trajectory=" + t.string()});
    argv.insert(argv.end(), {"--out", "articulation=" + out.string()});
    return run(argv);
  }
};

TEST_F(InteractE2E, RealPr2RunsGetTheirJointTypeAndConsistentDoors) {
  const std::string folder = "tum-vision/articulation/3bb714fcde14b8d47977bd3b3da2c2cd13ebe685/articulation_tutorials/demo_fitting/data/mechanisms_iros_2010/";
  if (testing::mirror_file(folder + "drawer/001.log").empty()) GTEST_SKIP() << "real-data mirror not found";
  const std::map<std::string, std::int32_t> expected = {{"drawer", 2}, {"left_door", 3}, {"right_door", 3}, {"dishwasher", 3}};
  for (const auto& [mechanism, type] : expected) {
    std::vector<fs::path> runs;
    for (const auto& e : fs::directory_iterator(testing::mirror_file(folder + mechanism + "/001.log").parent_path())) runs.push_back(e.path());
    std::sort(runs.begin(), runs.end());
    const auto r = interact(runs, dir / (mechanism + ".h5"));
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    const H5File file = H5File::open_read(dir / (mechanism + ".h5"));
    const auto types = file.read<std::int32_t>("/type").data;
    EXPECT_EQ(types, std::vector<std::int32_t>(runs.size(), type)) << mechanism;
    if (type != 3) continue;
    // One mechanism opened 7-8 times: the radius and the axis agree across runs (measured:
    // radius spread at most 3.6 cm, axes within 8 degrees of their mean).
    const auto radius = file.read<double>("/radius").data;
    const auto axis = file.read<double>("/axis").data;
    EXPECT_LT(*std::max_element(radius.begin(), radius.end()) - *std::min_element(radius.begin(), radius.end()), 0.05) << mechanism;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < radius.size(); ++i) mean += Eigen::Vector3d(axis[3 * i], axis[3 * i + 1], axis[3 * i + 2]);
    mean.normalize();
    for (std::size_t i = 0; i < radius.size(); ++i)
      EXPECT_LT(std::acos(std::min(1.0, mean.dot(Eigen::Vector3d(axis[3 * i], axis[3 * i + 1], axis[3 * i + 2])))) * 180 / M_PI, 10.0)
          << mechanism << " run " << i;
  }
}

TEST_F(InteractE2E, ASimulatedKitchensFrontsAreMeasuredAgainstTheirJoints) {
  const auto sim = run({bin("semap-simulate"), "--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string(), "--seed", "3",
                        "--out", "dataset=" + (dir / "ds").string()});
  ASSERT_EQ(sim.exit_code, 0) << sim.stderr_text;
  const auto r = run({bin("semap-interact"), "--in", "dataset=" + (dir / "ds").string(), "--out", "articulation=" + (dir / "a.h5").string(),
                      "--out", "diffs=" + (dir / "diffs").string(), "--out", "pictures=" + (dir / "pictures").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_TRUE(fs::is_regular_file(dir / "diffs/interaction_000.pcd"));
  // Scans that do not overlap (episode 0's scan after replaced by a scan from elsewhere): that
  // front is a failed record with the reason, the rest as before.
  fs::copy_file(dir / "ds/scans/scan_001.h5", dir / "ds/interactions/000/after.h5", fs::copy_options::overwrite_existing);
  const auto mixed = run({bin("semap-interact"), "--in", "dataset=" + (dir / "ds").string(), "--out", "articulation=" + (dir / "b.h5").string()});
  ASSERT_EQ(mixed.exit_code, 0) << mixed.stderr_text;
  EXPECT_NE(mixed.stderr_text.find("do not overlap"), std::string::npos);
  EXPECT_TRUE(std::isnan(H5File::open_read(dir / "b.h5").read<double>("/front/width").data[0]));
  EXPECT_GT(fs::file_size(dir / "pictures/interaction_000.png"), 1000u);
  const auto e = run({bin("semap-evaluate"), "--in", "articulation=" + (dir / "a.h5").string(), "--in", "dataset=" + (dir / "ds").string(), "--out",
                      "report=" + (dir / "r.md").string(), "--out", "metrics=" + (dir / "m.json").string()});
  ASSERT_EQ(e.exit_code, 0) << e.stderr_text;
  const auto metrics = nlohmann::json::parse(testing::read_text(dir / "m.json"));
  EXPECT_GT(metrics.at("interactions").get<int>(), 0);
  EXPECT_EQ(metrics.at("type_right"), metrics.at("interactions"));
  EXPECT_LT(metrics.at("axis_error_deg").at("worst").get<double>(), 2.0);
  // The fronts seen after opening come within 5 cm in width (measured on this small, sparse
  // preset: 4.1 cm median, 7.5 cm worst; the default kitchen's are in benchmarks/results/interact.md).
  EXPECT_GT(metrics.at("fronts_measured").get<int>(), 0);
  EXPECT_LT(metrics.at("width_error_cm").at("median").get<double>(), 5.0);
}

// The small kitchen under the UTM-30LX preset: each scan's mixed points at depth edges and its
// grazing returns (range noise grown tenfold at 84 degrees) differ from the other scan's, so the
// difference of before and after is full of them and the drawers by the side wall came out as
// clusters a metre and a half tall. Deciding what is new without them (interact.veiling_min_angle_deg,
// 10 by default) the fronts measure within 2 cm in the median (measured: width 1.6, height 1.6 cm;
// with them: 2.7, 8.5 cm).
TEST_F(InteractE2E, ARealLasersMixedAndGrazingPointsDoNotSwallowTheFront) {
  const auto sim =
      run({bin("semap-simulate"), "--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string(),
           "--seed", "3", "--set", "simulate.sensor=utm30lx", "--out", "dataset=" + (dir / "ds").string()});
  ASSERT_EQ(sim.exit_code, 0) << sim.stderr_text;
  const auto errors = [&](const std::string& veiling) {
    const auto a = dir / ("a" + veiling + ".h5"), m = dir / ("m" + veiling + ".json");
    const auto r = run({bin("semap-interact"), "--set", "interact.veiling_min_angle_deg=" + veiling, "--in",
                        "dataset=" + (dir / "ds").string(), "--out", "articulation=" + a.string()});
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    const auto e =
        run({bin("semap-evaluate"), "--in", "articulation=" + a.string(), "--in", "dataset=" + (dir / "ds").string(),
             "--out", "report=" + (dir / (veiling + ".md")).string(), "--out", "metrics=" + m.string()});
    EXPECT_EQ(e.exit_code, 0) << e.stderr_text;
    const auto metrics = nlohmann::json::parse(testing::read_text(m));
    return std::pair{metrics.at("width_error_cm").at("median").get<double>(),
                     metrics.at("height_error_cm").at("median").get<double>()};
  };
  const auto [width, height] = errors("10");
  EXPECT_LT(std::abs(width), 2.0);
  EXPECT_LT(std::abs(height), 2.0);
  EXPECT_GT(std::abs(errors("0").second), 2.0);
}

// No episodes (no handle, nowhere to stand, interactions = 0): nothing to fit is no error. The
// articulation is empty and says why, its evaluation has nothing to count, and the map still
// assembles, its fronts typed by their shape (issue 31).
TEST_F(InteractE2E, ADatasetWithoutEpisodesGivesAnEmptyArticulationThatSaysWhy) {
  const auto sim = run({bin("semap-simulate"), "--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string(), "--seed", "3",
                        "--set", "simulate.interactions=0", "--out", "dataset=" + (dir / "ds").string()});
  ASSERT_EQ(sim.exit_code, 0) << sim.stderr_text;
  ASSERT_FALSE(fs::exists(dir / "ds/interactions"));
  const auto truth = nlohmann::json::parse(testing::read_text(dir / "ds/truth.json"));
  ASSERT_FALSE(truth.at("fronts_not_opened").empty());
  EXPECT_NE(truth.at("fronts_not_opened")[0].at("why").get<std::string>().find("interaction limit"), std::string::npos);
  EXPECT_NE(testing::read_text(dir / "ds/notes.md").find("Fronts the robot did not open"), std::string::npos);
  const auto r = run({bin("semap-interact"), "--in", "dataset=" + (dir / "ds").string(), "--out", "articulation=" + (dir / "a.h5").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("no interaction episodes"), std::string::npos);
  const H5File a = H5File::open_read(dir / "a.h5");
  EXPECT_TRUE(a.read<std::int32_t>("/type").data.empty());
  EXPECT_NE(a.string_attribute("/", "empty_because").find("no front was opened"), std::string::npos);
  const auto e = run({bin("semap-evaluate"), "--in", "articulation=" + (dir / "a.h5").string(), "--in", "dataset=" + (dir / "ds").string(), "--out",
                      "report=" + (dir / "r.md").string(), "--out", "metrics=" + (dir / "m.json").string()});
  ASSERT_EQ(e.exit_code, 0) << e.stderr_text;
  EXPECT_EQ(nlohmann::json::parse(testing::read_text(dir / "m.json")).at("interactions").get<int>(), 0);
  // A folder that is no dataset is still bad input.
  const auto bad = run({bin("semap-interact"), "--in", "dataset=" + (dir / "nothing").string(), "--out", "articulation=" + (dir / "b.h5").string()});
  EXPECT_EQ(bad.exit_code, 2) << bad.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "b.h5"));
}

TEST_F(InteractE2E, BadTrajectoriesAreRecordsOrOneLineErrors) {
  testing::write_text(dir / "still.log", std::string(20 * 1, ' ') + "\n" + [] {
    std::string s;
    for (int i = 0; i < 20; ++i) s += "0.5 0.2 0.7\n";
    return s;
  }());
  testing::write_text(dir / "one.log", "0.5 0.2 0.7\n");
  std::string with_nan;
  for (int i = 0; i < 30; ++i) with_nan += (i == 7 ? std::string("nan") : std::to_string(0.5 + 0.01 * i)) + " 0.2 0.7\n";
  testing::write_text(dir / "nan.log", with_nan);
  const auto r = interact({dir / "still.log", dir / "one.log", dir / "nan.log"}, dir / "a.h5");
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const H5File file = H5File::open_read(dir / "a.h5");
  EXPECT_EQ(file.read<std::int32_t>("/type").data, (std::vector<std::int32_t>{0, 0, 0}));  // not articulated, each with its reason
  const std::string why = file.string_attribute("/type", "why");
  EXPECT_NE(why.find("nothing opened"), std::string::npos);
  EXPECT_NE(why.find("too few"), std::string::npos);
  EXPECT_NE(why.find("not finite"), std::string::npos);
  // Unreadable input: exit 2 naming the file and line, nothing written.
  testing::write_text(dir / "bad.log", "0.5 0.2 0.7\n0.5 zero 0.7\n");
  const auto bad = interact({dir / "bad.log"}, dir / "b.h5");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.stderr_text.find("bad.log:2"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "b.h5"));
  EXPECT_EQ(interact({dir / "missing.log"}, dir / "c.h5").exit_code, 2);
  EXPECT_EQ(run({bin("semap-interact"), "--out", "articulation=" + (dir / "d.h5").string()}).exit_code, 2);
}

}  // namespace
}  // namespace semap
