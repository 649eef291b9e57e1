// Real laser data through semap-preprocess: PCL's room scan (binary_compressed, 112 586
// points from a real scanner). Skips when the data mirror is not beside the checkout.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "semap/common/atomic_file.hpp"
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

// A cluttered tuning scene (learn33, datasets/splits.toml) with a 16 cm strip of its table in
// shadow across the whole table, wider than the 10 cm clustering: the pieces on either side are
// one surface because the strip is shadow or what stands on the table, and the evaluation
// reports a table that does split (shadow_gap = 0) as split.
TEST_F(RealData, AMosdTableSplitByAShadowIsOneSurface) {
  const auto scene = testing::mirror_file(
      "PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/segmentation/mOSD/learn/learn33.pcd");
  if (scene.empty()) GTEST_SKIP() << "real-data mirror not found";
  PointCloud cloud = read_pcd(scene);
  // The table's plane (least squares over its labelled points) and the middle of its extent in x.
  std::vector<float> xs;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> on_table;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.labels[i] >= 1 && cloud.labels[i] <= 9 && cloud.points[i].allFinite())
      xs.push_back(cloud.points[i].x()), on_table.push_back(cloud.points[i].cast<double>()),
          centroid += on_table.back();
  centroid /= double(on_table.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& q : on_table) scatter += (q - centroid) * (q - centroid).transpose();
  const Eigen::Vector3d normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
  std::nth_element(xs.begin(), xs.begin() + std::ptrdiff_t(xs.size() / 2), xs.end());
  const float middle = xs[xs.size() / 2];
  // In the strip, whatever lies on the table's plane (the table, the feet of what stands on it)
  // is in shadow; what stands higher stays.
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.points[i].allFinite() && std::abs(cloud.points[i].x() - middle) < 0.08f &&
        std::abs(normal.dot(cloud.points[i].cast<double>() - centroid)) < 0.02)
      cloud.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()), cloud.labels[i] = 0;
  const fs::path shadowed = dir / "learn33_shadowed.pcd";
  write_file_atomically(shadowed, encode_pcd(cloud, PcdFormat::Binary));
  auto table = [&](const std::string& shadow_gap) {
    const fs::path surfaces = dir / ("s" + shadow_gap + ".h5"), metrics = dir / ("m" + shadow_gap + ".json");
    auto r = testing::run({testing::bin("semap-surfaces").string(), "--config",
                           (testing::source_dir() / "configs/mosd.toml").string(), "--set",
                           "surfaces.shadow_gap=" + shadow_gap, "--in", "cloud=" + shadowed.string(), "--out",
                           "surfaces=" + surfaces.string()});
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    r = testing::run({testing::bin("semap-evaluate").string(), "--in", "surfaces=" + surfaces.string(), "--in",
                      "labelled=" + shadowed.string(), "--out", "report=" + (dir / "report.md").string(), "--out",
                      "metrics=" + metrics.string()});
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    return nlohmann::json::parse(testing::read_text(metrics));
  };
  const auto joined = table("0.5"), split = table("0");
  EXPECT_FALSE(joined.at("split").get<bool>());
  EXPECT_GE(joined.at("iou").get<double>(), 0.99);
  EXPECT_TRUE(split.at("split").get<bool>());
  EXPECT_EQ(split.at("table_pieces").get<int>(), 2);
  EXPECT_LT(split.at("iou").get<double>(), 0.8);
}

// The same room scans through semap-import (a PCD folder and a TUM poses file with the
// tutorial's guess), as pipelines/room_scans.toml runs them: the dataset route registers them
// where the folder route does.
TEST_F(RealData, PclsRoomScansImportedWithAPosesFileRegisterAsTheFolderItself) {
  const std::string folder = "PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/tutorials/";
  const auto first = testing::mirror_file(folder + "room_scan1.pcd"), second = testing::mirror_file(folder + "room_scan2.pcd");
  if (first.empty() || second.empty()) GTEST_SKIP() << "real-data mirror not found";
  fs::create_directories(dir / "raw");
  fs::copy_file(first, dir / "raw/room_scan1.pcd");
  fs::copy_file(second, dir / "raw/room_scan2.pcd");
  const std::string config = (testing::source_dir() / "configs/room_scans.toml").string();
  auto stage = [&](const std::vector<std::string>& args) {
    std::vector<std::string> argv = {testing::bin(args[0]).string(), "--config", config};
    argv.insert(argv.end(), args.begin() + 1, args.end());
    const auto r = testing::run(argv);
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  };
  stage({"semap-import", "--in", "clouds=" + (dir / "raw").string(), "--in", "poses=" + (testing::source_dir() / "configs/room_scans_poses.txt").string(),
         "--out", "dataset=" + (dir / "ds").string()});
  stage({"semap-colorize", "--in", "dataset=" + (dir / "ds").string(), "--out", "clouds=" + (dir / "col").string()});
  stage({"semap-preprocess", "--in", "clouds=" + (dir / "col").string(), "--out", "clouds=" + (dir / "pre_ds").string()});
  stage({"semap-register", "--set", "method=point_to_plane", "--in", "dataset=" + (dir / "ds").string(), "--in", "clouds=" + (dir / "pre_ds").string(),
         "--out", "poses=" + (dir / "ds.h5").string(), "--out", "cloud=" + (dir / "ds.pcd").string()});
  stage({"semap-preprocess", "--in", "clouds=" + (dir / "raw").string(), "--out", "clouds=" + (dir / "pre").string()});
  stage({"semap-register", "--set", "method=point_to_plane", "--in", "clouds=" + (dir / "pre").string(), "--in",
         "initial=" + (testing::source_dir() / "configs/register/room_scans_initial.toml").string(), "--out", "poses=" + (dir / "folder.h5").string(),
         "--out", "cloud=" + (dir / "folder.pcd").string()});
  auto second_pose = [&](const fs::path& file) {
    const auto m = H5File::open_read(file).read<double>("/map_from_scan").data;
    return rigid_from_row_major(std::vector<double>(m.begin() + 16, m.end()), file.string());
  };
  const Eigen::Isometry3d difference = second_pose(dir / "ds.h5").inverse() * second_pose(dir / "folder.h5");
  EXPECT_LT(difference.translation().norm(), 0.01);
  EXPECT_LT(std::abs(Eigen::AngleAxisd(difference.linear()).angle()) * 180 / M_PI, 0.2);
}

// Single real clouds as single-scan datasets (pipelines/real_cloud.toml): an mOSD Kinect frame
// (organized and coloured: its own camera image) and PCL's plane test cloud run through
// colorize, preprocess, register, planes and surfaces.
TEST_F(RealData, AnMosdFrameAndPclsPlaneCloudRunAsSingleScanDatasets) {
  const auto mosd = testing::mirror_file("PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/segmentation/mOSD/learn/learn0.pcd");
  const auto plane = testing::mirror_file("PointCloudLibrary/pcl/1fdb03883eab28f642e938d9bf4d317903212cb4/test/sac_plane_test.pcd");
  if (mosd.empty() || plane.empty()) GTEST_SKIP() << "real-data mirror not found";
  for (const auto& cloud : {mosd, plane}) {
    const fs::path out = dir / cloud.stem();
    const auto r = testing::run({testing::bin("semap-run").string(), (testing::source_dir() / "pipelines/real_cloud.toml").string(), "--dataset",
                                 cloud.string(), "--out", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    const RawScan scan = read_raw_scan(out / "dataset/scans/scan_000.h5");
    const H5File planes = H5File::open_read(out / "planes.h5");
    EXPECT_GE(planes.read<double>("/area").data.size(), 1u) << cloud;
    const auto areas = H5File::open_read(out / "surfaces.h5").read<double>("/area").data;
    ASSERT_GE(areas.size(), 1u) << cloud;
    if (cloud == mosd) {
      EXPECT_EQ(scan.images.size(), 1u);  // the Kinect's own pixels, intrinsics fitted
      EXPECT_NEAR(scan.images[0].fx, 525, 30);
      EXPECT_GT(*std::max_element(areas.begin(), areas.end()), 0.4);  // the table: measured 0.53 m2
      // At the cloud's own resolution (a 1 cm map, not the laser maps' 3 cm): a plane labelled
      // table, and the largest surface at the labelled table's height (measured 0.03 cm off).
      const auto labels = planes.read<std::int32_t>("/label").data;
      EXPECT_NE(std::find(labels.begin(), labels.end(), 4), labels.end());  // 4: table
      const H5File surfaces = H5File::open_read(out / "surfaces.h5");
      const auto heights = surfaces.read<double>("/height").data, normals = surfaces.read<double>("/normal").data;
      const std::size_t k = std::size_t(std::max_element(areas.begin(), areas.end()) - areas.begin());
      const Eigen::Vector3d normal(normals[3 * k], normals[3 * k + 1], normals[3 * k + 2]);
      const PointCloud labelled = read_pcd(cloud);
      std::vector<double> table;
      for (std::size_t i = 0; i < labelled.size(); ++i)
        if (labelled.labels[i] >= 1 && labelled.labels[i] <= 9 && labelled.points[i].allFinite())
          table.push_back(normal.dot(labelled.points[i].cast<double>()));
      std::nth_element(table.begin(), table.begin() + std::ptrdiff_t(table.size() / 2), table.end());
      EXPECT_NEAR(heights[k], table[table.size() / 2], 0.01);
    } else {
      EXPECT_TRUE(scan.images.empty());
    }
  }
}

// The paper's own kitchen (its authors' IAS kitchen model) through the whole job of
// pipelines/ias_kitchen.toml: the run's report carries the papers' figures beside the run's,
// every row filled from this run's evaluations, and the findings a user relies on hold: every
// front opened has its container of the right type, the joints are right, most handles are found
// with few false ones, registration within a centimetre or so. The bounds are what every one of
// five pose sets (simulate seeds 1-5, 13 poses on the 5 cm floor grid) meets: handles 18-20 of 22,
// 0-2 false, registration median 0.25-1.0 cm, worst 0.9-3.2 cm. On the 10 cm grid, with a strip
// behind the model's main wall, seed 1 found 21 with none false and 0.7 cm, and seeds 2 and 3 put
// scans 19 cm and 1.2 m off.
TEST_F(RealData, TheIasKitchensRunReportsThePapersFiguresBesideItsOwn) {
  const auto urdf = testing::mirror_file(
      "christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/kitchen_model/ias_kitchen_defs/kitchen/ias_kitchen.urdf.xml");
  if (urdf.empty()) GTEST_SKIP() << "the IAS kitchen model is not in the data mirror";
  const auto r = testing::run({testing::bin("semap-run").string(), (testing::source_dir() / "pipelines/ias_kitchen.toml").string(), "--dataset",
                               urdf.parent_path().parent_path().string(), "--out", (dir / "ias").string(), "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("report: "), std::string::npos);
  const std::string html = testing::read_text(dir / "ias/report.html");
  const auto figures = nlohmann::json::parse(testing::read_text(dir / "ias/report.json")).at("figures");
  // Every row of the papers' table, with the paper's figure and this run's.
  for (const char* paper : {"17 of 18", "360 s (512 s for plain ICP)", "every opened front", "3 of 3", "missed a sideboard"})
    EXPECT_NE(html.find(paper), std::string::npos) << paper;
  EXPECT_NE(html.find(std::to_string(figures.at("handles_found").get<int>()) + " of 22, " + std::to_string(figures.at("handles_false").get<int>()) +
                      " false"),
            std::string::npos);
  EXPECT_NE(html.find("SLAM trajectory error"), std::string::npos);
  EXPECT_GE(figures.at("handles_found").get<int>(), 18);
  EXPECT_LE(figures.at("handles_false").get<int>(), 2);
  EXPECT_EQ(figures.at("joints_right").get<int>(), figures.at("interactions").get<int>());
  EXPECT_EQ(figures.at("interactions").get<int>(), 22);
  EXPECT_LT(figures.at("registration_median_cm").get<double>(), 1.5);
  EXPECT_LT(figures.at("registration_worst_cm").get<double>(), 5.0);
  EXPECT_LT(figures.at("slam_rms_cm").get<double>(), figures.at("odometry_rms_cm").get<double>());
  EXPECT_EQ(figures.at("surfaces_observable_met").get<int>(), figures.at("surfaces_observable").get<int>());
  // The map's containers: every truth front's, of the right type.
  const auto map = nlohmann::json::parse(testing::read_text(dir / "ias/map/evaluation.json")).at("containers");
  EXPECT_EQ(map.at("matched"), map.at("truth_fronts"));
  // Of the right type wherever the model's structure tells it: all but the fridge, whose 0.97 m
  // side-hinged door could as well be a tall cupboard's (docs/simulator.md).
  EXPECT_EQ(map.at("type_known").get<int>(), map.at("truth_fronts").get<int>() - 1);
  EXPECT_EQ(map.at("type_right"), map.at("type_known"));
  // Each step's section says what it shows (the papers' table, registration, the map).
  EXPECT_NE(html.find("What Blodow et al. (IROS 2011) and Trevor et al. report"), std::string::npos);
  EXPECT_NE(html.find("Registration against the simulator's truth"), std::string::npos);
}

}  // namespace
}  // namespace semap
