// semap-register on a simulated kitchen: map-from-scan against the simulator's true poses
// (relative to the first scan, which anchors the map at its odometry).
#include <gtest/gtest.h>

#include <cmath>

#include "semap/common/hdf5.hpp"
#include "semap/common/raw_scan.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

using testing::bin;
using testing::run;

Eigen::Isometry3d planar(const std::vector<double>& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p[0], p[1], 0);
  t.linear() = Eigen::AngleAxisd(p[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

class RegisterE2E : public testing::TempDirTest {};

TEST_F(RegisterE2E, PlanarIcpRecoversTheTruePosesFromNoisyOdometry) {
  const std::string config = (testing::source_dir() / "configs/datasets/kitchen-small.toml").string();
  // Odometry 20 cm / 5 degrees off; turns in place exact: this checks the pose level (the local step is
  // measured on the default dataset, benchmarks/results/register.md).
  ASSERT_EQ(run({bin("semap-simulate"), "--config", config, "--seed", "4", "--set", "interactions=0", "--set", "turn_sigma_deg=0", "--set",
                 "odometry_sigma_xy=0.2", "--set", "odometry_sigma_yaw_deg=5", "--out", "dataset=" + (dir / "ds").string()})
                .exit_code,
            0);
  ASSERT_EQ(run({bin("semap-colorize"), "--in", "dataset=" + (dir / "ds").string(), "--out", "clouds=" + (dir / "c").string()}).exit_code, 0);
  ASSERT_EQ(run({bin("semap-preprocess"), "--set", "voxel_size=0.03", "--in", "clouds=" + (dir / "c").string(), "--out",
                 "clouds=" + (dir / "p").string()})
                .exit_code,
            0);
  const auto r = run({bin("semap-register"), "--in", "dataset=" + (dir / "ds").string(), "--in", "clouds=" + (dir / "p").string(), "--out",
                      "poses=" + (dir / "poses.h5").string(), "--out", "cloud=" + (dir / "map.pcd").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  ASSERT_EQ(run({bin("semap-inspect"), (dir / "poses.h5").string()}).exit_code, 0);
  const H5File poses = H5File::open_read(dir / "poses.h5");
  const auto estimates = poses.read<double>("/map_from_scan");
  ASSERT_EQ(estimates.dim(0), 3u);
  std::vector<Eigen::Isometry3d> estimate, truth;
  for (std::size_t i = 0; i < 3; ++i) {
    estimate.push_back(rigid_from_row_major(std::vector<double>(estimates.data.begin() + 16 * i, estimates.data.begin() + 16 * (i + 1)), "poses"));
    const H5File t = H5File::open_read(dir / "ds/truth" / ("scan_00" + std::to_string(i) + ".h5"));
    truth.push_back(planar(t.read<double>("/true_pose").data));
  }
  EXPECT_EQ(poses.read<std::int32_t>("/pair/converged").data, (std::vector<std::int32_t>{1, 1, 1}));
  for (std::size_t i = 1; i < 3; ++i) {
    const Eigen::Isometry3d error = (truth[0].inverse() * truth[i]).inverse() * (estimate[0].inverse() * estimate[i]);
    EXPECT_LT(error.translation().norm(), 0.01) << "scan " << i;  // 1 cm
    EXPECT_LT(std::abs(Eigen::AngleAxisd(error.linear()).angle()) * 180 / M_PI, 0.2) << "scan " << i;
  }
}

}  // namespace
}  // namespace semap
