// semap-register as a user runs it: on a small simulated kitchen against the simulator's true
// poses (relative to the first scan, which anchors the map at its odometry), every method
// behind `register.method`, the evaluation table, byte-identical reruns, and bad inputs.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <limits>

#include "semap/common/hdf5.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/raw_scan.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using testing::bin;
using testing::run;

// One small dataset for the whole suite: 3 scan poses, odometry 20 cm / 5 degrees off, each
// turn in place off by 0.5 degrees (the local step's job), preprocessed at 3 cm.
class RegisterE2E : public testing::TempDirTest {
 protected:
  // One per process: ctest runs each test in a process of its own, two at a time.
  static fs::path shared() { return fs::path(SEMAP_TEST_TMP) / ("register-suite-" + std::to_string(::getpid())); }
  static void SetUpTestSuite() {
    fs::remove_all(shared());
    fs::create_directories(shared());
    const std::string config = (testing::source_dir() / "configs/datasets/kitchen-small.toml").string();
    const auto sim = run({bin("semap-simulate"), "--config", config, "--seed", "4", "--set", "interactions=0", "--set", "odometry_sigma_xy=0.2",
                          "--set", "odometry_sigma_yaw_deg=5", "--out", "dataset=" + (shared() / "ds").string()});
    ASSERT_EQ(sim.exit_code, 0) << sim.stderr_text;
    ASSERT_EQ(run({bin("semap-colorize"), "--in", "dataset=" + (shared() / "ds").string(), "--out", "clouds=" + (shared() / "c").string()}).exit_code, 0);
    ASSERT_EQ(run({bin("semap-preprocess"), "--set", "voxel_size=0.03", "--in", "clouds=" + (shared() / "c").string(), "--out",
                   "clouds=" + (shared() / "p").string()})
                  .exit_code,
              0);
  }
  static void TearDownTestSuite() { fs::remove_all(shared()); }

  ProcessResult register_scans(const std::vector<std::string>& extra, const fs::path& clouds = shared() / "p", const std::string& out = "") {
    std::vector<std::string> argv = {bin("semap-register"), "--in", "dataset=" + (shared() / "ds").string(), "--in", "clouds=" + clouds.string(),
                                     "--out", "poses=" + (dir / (out + "poses.h5")).string(), "--out", "cloud=" + (dir / (out + "map.pcd")).string()};
    // The small preset is sparse (14 laser lines, preprocessed at 3 cm): it is registered at a
    // 4 cm sample, not the default 7 cm meant for default-density scans.
    // The odometry error is stated as the dataset's (the pose graph and the plausibility check use it).
    argv.insert(argv.end(), {"--set", "registration_voxel=0.04", "--set", "odometry_sigma_xy=0.2", "--set", "odometry_sigma_yaw_deg=5"});
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run(argv);
  }

  // Largest error over the scans, in cm and degrees, of map-from-scan relative to the first scan.
  std::pair<double, double> worst_error(const fs::path& poses_file) {
    const H5File poses = H5File::open_read(poses_file);
    const auto estimates = poses.read<double>("/map_from_scan");
    std::vector<Eigen::Isometry3d> estimate, truth;
    for (std::size_t i = 0; i < estimates.dim(0); ++i) {
      estimate.push_back(rigid_from_row_major(std::vector<double>(estimates.data.begin() + 16 * i, estimates.data.begin() + 16 * (i + 1)), "poses"));
      const auto t = H5File::open_read(shared() / "ds/truth" / ("scan_00" + std::to_string(i) + ".h5")).read<double>("/true_pose").data;
      truth.push_back(planar_isometry(t[0], t[1], t[2]));
    }
    double cm = 0, deg = 0;
    for (std::size_t i = 1; i < estimate.size(); ++i) {
      const Eigen::Isometry3d error = (truth[0].inverse() * truth[i]).inverse() * (estimate[0].inverse() * estimate[i]);
      cm = std::max(cm, error.translation().norm() * 100);
      deg = std::max(deg, std::abs(Eigen::AngleAxisd(error.linear()).angle()) * 180 / M_PI);
    }
    return {cm, deg};
  }
};

TEST_F(RegisterE2E, PlanarIcpRecoversTheTruePosesFromNoisyOdometry) {
  const auto r = register_scans({});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  ASSERT_EQ(run({bin("semap-inspect"), (dir / "poses.h5").string()}).exit_code, 0);
  const H5File poses = H5File::open_read(dir / "poses.h5");
  EXPECT_EQ(poses.read<std::int32_t>("/registered").data, (std::vector<std::int32_t>{1, 1, 1}));
  EXPECT_EQ(poses.read<std::int32_t>("/pairs/converged").data.size(), 3u);  // 0-1, 0-2, 1-2: each pair overlaps
  EXPECT_EQ(poses.string_attribute("/", "pose_graph"), "solved");
  // The local step found and corrected the turns (each 0.5 degrees off in this dataset).
  for (const double c : poses.read<double>("/local/largest_correction_deg").data) EXPECT_GT(c, 0.05);
  const auto [cm, deg] = worst_error(dir / "poses.h5");
  EXPECT_LT(cm, 1.0);   // the bar, met here by the worst scan
  EXPECT_LT(deg, 0.2);
  const PointCloud map = read_pcd(dir / "map.pcd");
  EXPECT_GT(map.size(), 10000u);
  EXPECT_TRUE(map.has_rgb() && map.has_normals());
}

// The camera's images are placed by their sweep's registered turn: each sweep's pose from
// read_scan_poses' corrections is within 0.2 degrees of its true one (relative to the first scan's
// first sweep), where the odometry's turns are 0.5 degrees off.
TEST_F(RegisterE2E, EachSweepIsPlacedByItsRegisteredTurn) {
  ASSERT_EQ(register_scans({}).exit_code, 0);
  const ScanPoses poses = read_scan_poses(dir / "poses.h5");
  std::vector<Eigen::Isometry3d> placed, odometry_placed, truth;
  for (std::size_t i = 0; i < poses.names.size(); ++i) {
    const RawScan raw = read_raw_scan(shared() / "ds/scans" / (poses.names[i] + ".h5"));
    const H5File true_scan = H5File::open_read(shared() / "ds/truth" / (poses.names[i] + ".h5"));
    const auto pose = true_scan.read<double>("/true_pose").data;
    ASSERT_EQ(poses.scan_from_sweep[i].size(), raw.sweeps.size()) << poses.names[i];
    for (std::size_t k = 0; k < raw.sweeps.size(); ++k) {
      Eigen::Isometry3d correction;
      ASSERT_TRUE(poses.sweep_correction(i, int(k), correction));
      placed.push_back(poses.map_from_scan[i] * correction * raw.sweeps[k].base_from_sweep);
      odometry_placed.push_back(poses.map_from_scan[i] * raw.sweeps[k].base_from_sweep);
      const auto rows = true_scan.read<double>("/sweeps/" + std::to_string(k) + "/true_base_from_sweep").data;
      truth.push_back(planar_isometry(pose[0], pose[1], pose[2]) * rigid_from_row_major(rows, "truth"));
    }
  }
  auto worst_deg = [&](const std::vector<Eigen::Isometry3d>& estimate) {
    double deg = 0;
    for (std::size_t j = 1; j < estimate.size(); ++j) {
      const Eigen::Isometry3d error = (truth[0].inverse() * truth[j]).inverse() * (estimate[0].inverse() * estimate[j]);
      deg = std::max(deg, std::abs(Eigen::AngleAxisd(error.linear()).angle()) * 180 / M_PI);
    }
    return deg;
  };
  EXPECT_LT(worst_deg(placed), 0.2);
  EXPECT_GT(worst_deg(odometry_placed), 0.3);
}

// Every method through the same interface, same inputs: all land near the truth.
TEST_F(RegisterE2E, EveryMethodRegistersTheScans) {
  for (const std::string method : {"icp", "point_to_plane", "gicp"}) {
    const auto r = register_scans({"--set", "method=" + method}, shared() / "p", method + "-");
    ASSERT_EQ(r.exit_code, 0) << method << ": " << r.stderr_text;
    const H5File poses = H5File::open_read(dir / (method + "-poses.h5"));
    EXPECT_EQ(poses.string_attribute("/", "method"), method);
    EXPECT_EQ(poses.read<std::int32_t>("/registered").data, (std::vector<std::int32_t>{1, 1, 1})) << method;
    const auto [cm, deg] = worst_error(dir / (method + "-poses.h5"));
    // From 20 cm / 5 degrees of odometry error per pose (about 50 cm between scans) on this sparse
    // preset (14 laser lines), the 6-DoF methods land within a few centimetres and a degree or
    // two (measured: icp and gicp 5 cm; on the default kitchen, benchmarks/results/register.md).
    EXPECT_LT(cm, 10.0) << method;
    EXPECT_LT(deg, 2.0) << method;
  }
  // One table over the runs, against the truth.
  std::vector<std::string> argv = {bin("semap-evaluate"), "--in", "dataset=" + (shared() / "ds").string(), "--out", "report=" + (dir / "t.md").string(),
                                   "--out", "metrics=" + (dir / "t.json").string()};
  for (const std::string method : {"icp", "point_to_plane", "gicp"}) argv.insert(argv.end(), {"--in", "poses=" + (dir / (method + "-poses.h5")).string()});
  const auto e = run(argv);
  ASSERT_EQ(e.exit_code, 0) << e.stderr_text;
  const std::string table = testing::read_text(dir / "t.md");
  for (const std::string method : {"| icp |", "| point_to_plane |", "| gicp |"}) EXPECT_NE(table.find(method), std::string::npos) << table;
  EXPECT_EQ(testing::count_lines(table), 9u) << table;  // title, blank, text, blank, header, rule, three runs
}

// A robot localised on its drive: semap-slam's trajectory (base laser and odometry) as the
// guesses, in place of each scan's own odometry (20 cm, 5 degrees off here).
TEST_F(RegisterE2E, StartsFromSlamsTrajectoryGivenAsInitialGuesses) {
  const auto slam = run({bin("semap-slam"), "--in", "dataset=" + (shared() / "ds").string(), "--out", "poses=" + (dir / "slam.h5").string()});
  ASSERT_EQ(slam.exit_code, 0) << slam.stderr_text;
  const auto r = register_scans({"--in", "initial=" + (dir / "slam.h5").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const H5File poses = H5File::open_read(dir / "poses.h5");
  EXPECT_EQ(poses.read<double>("/odometry").data, H5File::open_read(dir / "slam.h5").read<double>("/map_from_scan").data);
  EXPECT_EQ(poses.read<std::int32_t>("/registered").data, (std::vector<std::int32_t>{1, 1, 1}));
  const auto [cm, deg] = worst_error(dir / "poses.h5");
  EXPECT_LT(cm, 1.0);
  EXPECT_LT(deg, 0.2);
  // An HDF5 file that is not a trajectory is refused, naming it.
  const auto bad = register_scans({"--in", "initial=" + (shared() / "ds/scans/scan_001.h5").string()}, shared() / "p", "bad-");
  EXPECT_EQ(bad.exit_code, 2) << bad.stderr_text;
  EXPECT_EQ(testing::count_lines(bad.stderr_text), 1u) << bad.stderr_text;
  EXPECT_NE(bad.stderr_text.find("scan_001.h5"), std::string::npos) << bad.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "bad-poses.h5"));
}

TEST_F(RegisterE2E, SameInputsSameBytes) {
  ASSERT_EQ(register_scans({}, shared() / "p", "a-").exit_code, 0);
  ASSERT_EQ(register_scans({}, shared() / "p", "b-").exit_code, 0);
  EXPECT_EQ(testing::read_text(dir / "a-poses.h5"), testing::read_text(dir / "b-poses.h5"));
  EXPECT_EQ(testing::read_text(dir / "a-map.pcd"), testing::read_text(dir / "b-map.pcd"));
}

// A scan placed far from the others by its guess overlaps nothing: it is reported as not
// registered and left out of the map, the others are still registered.
TEST_F(RegisterE2E, AScanWithNoOverlapIsReportedNotRegistered) {
  testing::write_text(dir / "guess.toml", "[scan_002]\ntranslation = [100.0, 0.0, 0.0]\n");
  const auto r = register_scans({"--in", "initial=" + (dir / "guess.toml").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("1 of 3 scans did not register"), std::string::npos) << r.stderr_text;
  const H5File poses = H5File::open_read(dir / "poses.h5");
  EXPECT_EQ(poses.read<std::int32_t>("/registered").data, (std::vector<std::int32_t>{1, 1, 0}));
  for (const auto& p : read_pcd(dir / "map.pcd").points) ASSERT_LT(p.x(), 50.f);  // nothing of scan_002 in the map
}

TEST_F(RegisterE2E, BadInputsExitTwoWithOneLineAndWriteNothing) {
  // A folder of clouds where one scan is empty, and one where one is all NaN.
  for (const std::string kind : {"empty", "nan"}) {
    const fs::path clouds = dir / kind;
    fs::copy(shared() / "p", clouds);
    PointCloud cloud = read_pcd(clouds / "scan_001.pcd");
    if (kind == "empty") cloud = cloud.subset({});
    for (auto& p : cloud.points) p.setConstant(std::nanf(""));
    testing::write_text(clouds / "scan_001.pcd", encode_pcd(cloud, PcdFormat::Binary));
    const auto r = register_scans({}, clouds, kind + "-");
    EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
    EXPECT_EQ(testing::count_lines(r.stderr_text), 1u) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find("scan_001.pcd"), std::string::npos) << r.stderr_text;
    EXPECT_FALSE(fs::exists(dir / (kind + "-poses.h5")));
    EXPECT_FALSE(fs::exists(dir / (kind + "-map.pcd")));
  }
  // Initial guesses that are not numbers, name no scan, or are not finite.
  for (const std::string guess : {"[scan_001]\ntranslation = [1, 2]\n", "[scan_009]\ntranslation = [1, 2, 3]\n",
                                  "[scan_001]\nrotation = [0, 0, 1, nan]\n", "[scan_001]\nspeed = 3\n"}) {
    testing::write_text(dir / "guess.toml", guess);
    const auto r = register_scans({"--in", "initial=" + (dir / "guess.toml").string()});
    EXPECT_EQ(r.exit_code, 2) << guess << r.stderr_text;
    EXPECT_EQ(testing::count_lines(r.stderr_text), 1u) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find("guess.toml"), std::string::npos) << r.stderr_text;
  }
  // Odometry that is not finite in a raw scan.
  const fs::path dataset = dir / "ds";
  fs::copy(shared() / "ds", dataset, fs::copy_options::recursive);
  RawScan scan = read_raw_scan(dataset / "scans/scan_001.h5");
  scan.odometry_yaw = std::numeric_limits<double>::infinity();
  {
    H5File file = H5File::create(dataset / "scans/scan_001.h5");
    write_raw_scan(file, scan);
    file.set_attribute("/", "artifact_type", std::string("raw_scan"));
    file.set_attribute("/", "schema_version", std::int64_t(1));
  }
  const auto r = run({bin("semap-register"), "--in", "dataset=" + dataset.string(), "--in", "clouds=" + (shared() / "p").string(), "--out",
                      "poses=" + (dir / "o.h5").string(), "--out", "cloud=" + (dir / "o.pcd").string()});
  EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("scan_001.h5: odometry is not finite"), std::string::npos) << r.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "o.h5"));
}

}  // namespace
}  // namespace semap
