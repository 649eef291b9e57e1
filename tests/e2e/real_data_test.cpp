// Real laser data through semap-preprocess: PCL's room scan (binary_compressed, 112 586
// points from a real scanner). Skips when the data mirror is not beside the checkout.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>

#include "semap/common/hdf5.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/raw_scan.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;

class RealData : public testing::TempDirTest {};

TEST_F(RealData, PreprocessesPclsRoomScan) {
  const auto scan = testing::mirror_file("PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/tutorials/room_scan1.pcd");
  if (scan.empty()) GTEST_SKIP() << "real-data mirror not found";
  const auto r = testing::run({testing::bin("semap-preprocess").string(), "--config", (testing::source_dir() / "configs/blodow2011.toml").string(),
                               "--in", "cloud=" + scan.string(), "--out", "cloud=" + (dir / "room.pcd").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const PointCloud out = read_pcd(dir / "room.pcd");
  EXPECT_GT(out.size(), 112586u * 8 / 10);  // outlier removal takes a few percent, not most
  EXPECT_LT(out.size(), 112586u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_TRUE(out.normals[i].allFinite()) << i;
    ASSERT_NEAR(out.normals[i].norm(), 1.f, 1e-4f) << i;
    ASSERT_GE(out.curvature[i], 0.f);
    ASSERT_LE(out.curvature[i], 1.f / 3.f + 1e-6f);  // lambda0 / sum is at most a third
  }
}

// PCL's two room scans registered from the NDT tutorial's guess, as pipelines/room_scans.toml
// does: a folder of PCDs, an initial-guess file, no dataset.
TEST_F(RealData, RegistersPclsTwoRoomScansFromTheTutorialsGuess) {
  const std::string folder = "PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/tutorials/";
  const auto first = testing::mirror_file(folder + "room_scan1.pcd"), second = testing::mirror_file(folder + "room_scan2.pcd");
  if (first.empty() || second.empty()) GTEST_SKIP() << "real-data mirror not found";
  std::filesystem::create_directories(dir / "raw");
  std::filesystem::copy_file(first, dir / "raw/room_scan1.pcd");
  std::filesystem::copy_file(second, dir / "raw/room_scan2.pcd");
  const std::string config = (testing::source_dir() / "configs/room_scans.toml").string();
  ASSERT_EQ(testing::run({testing::bin("semap-preprocess").string(), "--config", config, "--in", "clouds=" + (dir / "raw").string(), "--out",
                          "clouds=" + (dir / "pre").string()})
                .exit_code,
            0);
  std::vector<Eigen::Isometry3d> poses;
  for (const std::string method : {"point_to_plane", "gicp"}) {
    const auto r = testing::run({testing::bin("semap-register").string(), "--config", config, "--set", "method=" + method, "--in",
                                 "clouds=" + (dir / "pre").string(), "--in",
                                 "initial=" + (testing::source_dir() / "configs/register/room_scans_initial.toml").string(), "--out",
                                 "poses=" + (dir / (method + ".h5")).string(), "--out", "cloud=" + (dir / (method + ".pcd")).string()});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    const H5File file = H5File::open_read(dir / (method + ".h5"));
    EXPECT_EQ(file.read<std::int32_t>("/registered").data, (std::vector<std::int32_t>{1, 1}));
    EXPECT_GT(file.read<double>("/to_map/fitness").data[1], 0.5);  // measured 0.56
    const auto m = file.read<double>("/map_from_scan").data;
    poses.push_back(rigid_from_row_major(std::vector<double>(m.begin() + 16, m.end()), method));
  }
  // Two different 6-DoF methods from the same guess agree (measured: 0.1 cm, 0.1 degrees).
  const Eigen::Isometry3d difference = poses[0].inverse() * poses[1];
  EXPECT_LT(difference.translation().norm(), 0.02);
  EXPECT_LT(std::abs(Eigen::AngleAxisd(difference.linear()).angle()) * 180 / M_PI, 0.5);
  // The guess is rough: registration moves room_scan2 by decimetres (measured 0.68 m).
  const Eigen::Isometry3d guess = Eigen::Translation3d(1.79387, 0.720047, 0) * Eigen::AngleAxisd(0.6931, Eigen::Vector3d::UnitZ());
  EXPECT_GT((guess.inverse() * poses[0]).translation().norm(), 0.1);
  EXPECT_LT((guess.inverse() * poses[0]).translation().norm(), 1.5);
}

// The labelled mOSD table-top scenes (Kinect, camera frame): the table as the largest surface
// with the up direction estimated (configs/mosd.toml), against the points labelled table.
TEST_F(RealData, FindsTheTableOfTheMosdScenesAgainstItsLabels) {
  const std::string folder = "PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/segmentation/mOSD/learn/";
  for (const char* scene : {"learn0", "learn33"}) {
    const auto cloud = testing::mirror_file(folder + scene + ".pcd");
    if (cloud.empty()) GTEST_SKIP() << "real-data mirror not found";
    const fs::path surfaces = dir / (std::string(scene) + ".h5"), metrics = dir / (std::string(scene) + ".json");
    auto r = testing::run({testing::bin("semap-surfaces").string(), "--config", (testing::source_dir() / "configs/mosd.toml").string(), "--in",
                           "cloud=" + cloud.string(), "--out", "surfaces=" + surfaces.string()});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    r = testing::run({testing::bin("semap-evaluate").string(), "--in", "surfaces=" + surfaces.string(), "--in", "labelled=" + cloud.string(), "--out",
                      "report=" + (dir / "report.md").string(), "--out", "metrics=" + metrics.string()});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    const auto m = nlohmann::json::parse(testing::read_text(metrics));
    EXPECT_GE(m.at("iou").get<double>(), 0.99) << scene;  // the plain 1 cm RANSAC plane: 0.995 and 0.983
  }
}

}  // namespace
}  // namespace semap
