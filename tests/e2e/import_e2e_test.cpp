// semap-import as a user runs it: the simulator's scans written as a ROS bag come back as the
// same raw scans (from the PointCloud2 sweeps and from the LaserScan lines); a bag written by
// ROS's own Python rosbag (a tilting laser at a wall, AMCL poses) assembles as the geometry
// says; folders of PCD scans with TUM or 4x4 poses land where the poses put them; bad bags,
// clouds and poses files are refused with one line and nothing written.
#include <gtest/gtest.h>

#include <cmath>

#include "semap/common/hash.hpp"
#include "semap/common/image.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/raw_scan.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using testing::bin;
using testing::run;

fs::path make_bags() { return testing::source_dir() / "tests/support/make_bags.py"; }

// The simulator's small kitchen with a planar tilting fan, as a dataset and as a bag, once.
const fs::path& simulated() {
  static const fs::path dir = [] {
    const fs::path d = testing::process_run_dir("import_sim");
    const auto r = run({bin("semap-simulate"), "--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string(), "--seed", "3",
                        "--set", "simulate.interactions=0", "--set", "simulate.laser_fan=tilted_plane", "--out", "dataset=" + (d / "sim").string(),
                        "--out", "bag=" + (d / "sim.bag").string()});
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    return d;
  }();
  return dir;
}

void expect_same_scans(const fs::path& expected_dir, const fs::path& actual_dir, double point_tolerance) {
  for (int i = 0; i < 3; ++i) {
    const std::string name = "scans/scan_00" + std::to_string(i) + ".h5";
    const RawScan a = read_raw_scan(expected_dir / name), b = read_raw_scan(actual_dir / name);
    EXPECT_NEAR(a.odometry_x, b.odometry_x, 1e-9);
    EXPECT_NEAR(a.odometry_y, b.odometry_y, 1e-9);
    EXPECT_NEAR(a.odometry_yaw, b.odometry_yaw, 1e-9);
    ASSERT_EQ(a.sweeps.size(), b.sweeps.size()) << name;
    for (std::size_t k = 0; k < a.sweeps.size(); ++k) {
      ASSERT_EQ(a.sweeps[k].points.size(), b.sweeps[k].points.size()) << name << " sweep " << k;
      double worst = 0;
      for (std::size_t p = 0; p < a.sweeps[k].points.size(); ++p) worst = std::max(worst, double((a.sweeps[k].points[p] - b.sweeps[k].points[p]).norm()));
      EXPECT_LE(worst, point_tolerance) << name << " sweep " << k;
      EXPECT_LT((a.sweeps[k].sensor_origin - b.sweeps[k].sensor_origin).norm(), 1e-6);
      EXPECT_LT((a.sweeps[k].base_from_sweep.matrix() - b.sweeps[k].base_from_sweep.matrix()).norm(), 1e-9);
    }
    ASSERT_EQ(a.images.size(), b.images.size()) << name;
    for (std::size_t j = 0; j < a.images.size(); ++j) {
      EXPECT_EQ(a.images[j].sweep, b.images[j].sweep);
      EXPECT_EQ(a.images[j].png, b.images[j].png);  // the same pixels, encoded alike
      EXPECT_DOUBLE_EQ(a.images[j].fx, b.images[j].fx);
      EXPECT_DOUBLE_EQ(a.images[j].cy, b.images[j].cy);
      EXPECT_LT((a.images[j].base_from_camera.matrix() - b.images[j].base_from_camera.matrix()).norm(), 1e-9);
    }
  }
}

class ImportE2E : public testing::TempDirTest {};

TEST_F(ImportE2E, TheSimulatorsBagImportsAsTheRawScansItWroteDirectly) {
  const fs::path& sim = simulated();
  // ROS's own reader sees the topics a PR2 publishes.
  const auto info = run({"/usr/bin/python3", "-c",
                         "import rosbag,sys; b=rosbag.Bag(sys.argv[1]); i=b.get_type_and_topic_info(); "
                         "print(' '.join(sorted('%s=%s:%d' % (t, v.msg_type, v.message_count) for t, v in i.topics.items())))",
                         (sim / "sim.bag").string()});
  ASSERT_EQ(info.exit_code, 0) << info.stderr_text;
  EXPECT_NE(info.stdout_text.find("/tilt_scanner_cloud=sensor_msgs/PointCloud2:12"), std::string::npos) << info.stdout_text;
  EXPECT_NE(info.stdout_text.find("/tilt_scan=sensor_msgs/LaserScan:"), std::string::npos);
  EXPECT_NE(info.stdout_text.find("/prosilica/image_rect_color/compressed=sensor_msgs/CompressedImage:72"), std::string::npos);
  EXPECT_NE(info.stdout_text.find("/tf_static=tf2_msgs/TFMessage:1"), std::string::npos);

  for (const std::string points : {"clouds", "laser_scans"}) {
    const auto r = run({bin("semap-import"), "--set", "import.points=" + points, "--in", "bag=" + (sim / "sim.bag").string(), "--out",
                        "dataset=" + (dir / points).string()});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    // Clouds carry the float points as they are; lines carry float ranges and angles.
    expect_same_scans(sim / "sim", dir / points, points == "clouds" ? 0.0 : 1e-4);
  }
  // The scan pose estimate from the odometry topic instead of tf: the same poses.
  ASSERT_EQ(run({bin("semap-import"), "--set", "import.pose_topic=/base_odometry/odom", "--in", "bag=" + (sim / "sim.bag").string(), "--out",
                 "dataset=" + (dir / "odometry_topic").string()})
                .exit_code,
            0);
  expect_same_scans(sim / "sim", dir / "odometry_topic", 0.0);
  // The same bag imported again: byte-identical files.
  ASSERT_EQ(run({bin("semap-import"), "--in", "bag=" + (sim / "sim.bag").string(), "--out", "dataset=" + (dir / "again").string()}).exit_code, 0);
  EXPECT_EQ(sha256_file(dir / "clouds/scans/scan_001.h5"), sha256_file(dir / "again/scans/scan_001.h5"));
}

TEST_F(ImportE2E, LaserScanLinesFromRosPythonAssembleIntoTheWallTheyMeasured) {
  ASSERT_EQ(run({"/usr/bin/python3", make_bags().string(), "wall", (dir / "wall.bag").string()}).exit_code, 0);
  const auto r = run({bin("semap-import"), "--set", "import.points=laser_scans", "--set", "import.image_topic=/prosilica/image_rect_color", "--set",
                      "import.pose_topic=/amcl_pose", "--in", "bag=" + (dir / "wall.bag").string(), "--out", "dataset=" + (dir / "ds").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (int s = 0; s < 2; ++s) {
    const RawScan scan = read_raw_scan(dir / ("ds/scans/scan_00" + std::to_string(s) + ".h5"));
    ASSERT_EQ(scan.sweeps.size(), 2u);  // up, then down: where the tilt turns back a sweep ends
    // Every beam that reaches the wall (make_bags.py: 181 beams of 1 degree, tilts 5 degrees apart).
    auto beams_on_wall = [](int first_tilt_deg, int step_deg, int lines) {
      std::size_t n = 0;
      for (int l = 0; l < lines; ++l)
        for (int b = 0; b < 181; ++b)
          n += std::cos((first_tilt_deg + step_deg * l) * M_PI / 180) * std::cos((b - 90) * M_PI / 180) > 0.2;
      return n;
    };
    EXPECT_EQ(scan.sweeps[0].points.size(), beams_on_wall(-30, 5, 13));
    EXPECT_EQ(scan.sweeps[1].points.size(), beams_on_wall(25, -5, 12));
    for (const auto& sweep : scan.sweeps) {
      EXPECT_LT((sweep.sensor_origin - Eigen::Vector3f(0.1f, 0, 1.2f)).norm(), 1e-6);
      for (const auto& p : sweep.points) ASSERT_NEAR(p.x(), 3.0, 1e-4);
    }
    // The raw bgr8 image as RGB, its intrinsics from K, its pose from tf_static.
    ASSERT_EQ(scan.images.size(), 1u);
    EXPECT_EQ(scan.images[0].sweep, 1);  // taken after the tilt turned back
    const Image pixels = decode_png(scan.images[0].png, "image");
    ASSERT_EQ(pixels.width, 4);
    EXPECT_EQ(pixels.at(3, 2)[0], 200);
    EXPECT_EQ(pixels.at(3, 2)[1], 40);
    EXPECT_EQ(pixels.at(3, 2)[2], 30);
    EXPECT_DOUBLE_EQ(scan.images[0].fx, 2.0);
    EXPECT_NEAR(scan.images[0].base_from_camera.translation().z(), 1.3, 1e-9);
    EXPECT_NEAR((scan.images[0].base_from_camera.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 0, 1e-9);  // looking ahead
    // The scan pose estimate is AMCL's (map frame), not odometry's.
    EXPECT_NEAR(scan.odometry_x, 10 + 0.5 * s, 1e-9);
    EXPECT_NEAR(scan.odometry_y, 20 + 0.2 * s, 1e-9);
    EXPECT_NEAR(scan.odometry_yaw, 0.5 + 0.1 * s, 1e-9);
  }
}

TEST_F(ImportE2E, PcdScansLandWhereTheirTumOr4x4PosesPutThem) {
  fs::create_directories(dir / "clouds");
  PointCloud a;
  a.points = {{1, 0, 0}, {0, 2, 0.5f}, {std::nanf(""), 0, 0}, {3, -1, 1}};
  a.width = 4;
  a.sensor_origin = {0, 0, 0.3f};
  testing::write_text(dir / "clouds/a.pcd", encode_pcd(a, PcdFormat::Ascii));
  // Its camera image beside it, with the intrinsics from the config.
  Image picture = blank_image(4, 3, 0x102030);
  const auto png = encode_png(picture);
  testing::write_text(dir / "clouds/a.png", std::string(png.begin(), png.end()));
  // An organized coloured cloud in a camera's optical frame: its own image, intrinsics fitted.
  PointCloud b;
  b.width = 32;
  b.height = 24;
  for (std::uint32_t v = 0; v < b.height; ++v)
    for (std::uint32_t u = 0; u < b.width; ++u) {
      const float z = 2.0f + 0.01f * float(u);
      b.points.push_back({(float(u) - 15.5f) * z / 50.0f, (float(v) - 11.5f) * z / 50.0f, z});
      b.rgb.push_back((u * 8) << 16 | (v * 10) << 8 | 7);
    }
  testing::write_text(dir / "clouds/b.pcd", encode_pcd(b, PcdFormat::BinaryCompressed));

  const Eigen::Isometry3d pose_a = Eigen::Translation3d(1, 2, 0.1) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX());
  const Eigen::Isometry3d pose_b = Eigen::Translation3d(-1, 0.5, 1.4) * Eigen::AngleAxisd(-2.0, Eigen::Vector3d::UnitZ());
  std::string tum = "# t x y z qx qy qz qw\n", matrices;
  for (const auto* pose : {&pose_a, &pose_b}) {
    const Eigen::Quaterniond q(pose->linear());
    char line[256];
    std::snprintf(line, sizeof line, "0 %.12f %.12f %.12f %.12f %.12f %.12f %.12f\n", pose->translation().x(), pose->translation().y(),
                  pose->translation().z(), q.x(), q.y(), q.z(), q.w());
    tum += line;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) matrices += std::to_string(pose->matrix()(r, c)) + (c < 3 ? " " : "\n");
    }
  }
  testing::write_text(dir / "tum.txt", tum);
  testing::write_text(dir / "matrices.txt", matrices);
  for (const std::string poses : {"tum", "matrices"}) {
    const auto r = run({bin("semap-import"), "--set", "import.camera_fx=3", "--set", "import.camera_fy=3", "--set", "import.camera_cx=1.5", "--in",
                        "clouds=" + (dir / "clouds").string(), "--in", "poses=" + (dir / (poses + ".txt")).string(), "--out", "dataset=" + (dir / poses).string()});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
    const RawScan with_png = read_raw_scan(dir / poses / "scans/scan_000.h5");
    ASSERT_EQ(with_png.images.size(), 1u);
    EXPECT_EQ(with_png.images[0].png, png);
    EXPECT_DOUBLE_EQ(with_png.images[0].fx, 3.0);
    EXPECT_DOUBLE_EQ(with_png.images[0].cx, 1.5);
    const PointCloud* clouds[2] = {&a, &b};
    const Eigen::Isometry3d* truth[2] = {&pose_a, &pose_b};
    for (int s = 0; s < 2; ++s) {
      const RawScan scan = read_raw_scan(dir / poses / ("scans/scan_00" + std::to_string(s) + ".h5"));
      ASSERT_EQ(scan.sweeps.size(), 1u);
      const Eigen::Isometry3d world_from_base = planar_isometry(scan.odometry_x, scan.odometry_y, scan.odometry_yaw) * scan.sweeps[0].base_from_sweep;
      std::size_t k = 0;
      for (const auto& p : clouds[s]->points) {
        if (!p.allFinite()) continue;  // NaN points are left out
        ASSERT_LT(k, scan.sweeps[0].points.size());
        EXPECT_LT((world_from_base * scan.sweeps[0].points[k++].cast<double>() - *truth[s] * p.cast<double>()).norm(), 1e-5);
      }
      EXPECT_EQ(k, scan.sweeps[0].points.size());
    }
    const RawScan with_image = read_raw_scan(dir / poses / "scans/scan_001.h5");
    ASSERT_EQ(with_image.images.size(), 1u);
    EXPECT_NEAR(with_image.images[0].fx, 50.0, 1e-3);
    EXPECT_NEAR(with_image.images[0].cy, 11.5, 1e-3);
    const Image pixels = decode_png(with_image.images[0].png, "image");
    EXPECT_EQ(pixels.width, 32);
    EXPECT_EQ(pixels.at(3, 2)[0], 24);
    EXPECT_EQ(pixels.at(3, 2)[1], 20);
  }
}

// Every bad input: exit 2, one line naming the file and the problem, the earlier output intact.
TEST_F(ImportE2E, BadBagsCloudsAndPosesFilesAreRefusedWithOneLine) {
  // An earlier output semap wrote (a folder output holding anything else is refused as such).
  ASSERT_EQ(run({bin("semap-generate-cloud"), "--set", "generate_cloud.points=500", "--out", "cloud=" + (dir / "earlier.pcd").string()}).exit_code, 0);
  ASSERT_EQ(run({bin("semap-import"), "--in", "clouds=" + (dir / "earlier.pcd").string(), "--out", "dataset=" + (dir / "out").string()}).exit_code, 0);
  const std::string earlier = testing::read_text(dir / "out/scans/scan_000.h5");
  auto refuse = [&](const std::vector<std::string>& args, const std::string& file, const std::string& says) {
    std::vector<std::string> argv = {bin("semap-import").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--out", "dataset=" + (dir / "out").string()});
    const auto r = run(argv);
    EXPECT_EQ(r.exit_code, 2) << says << ": " << r.stderr_text;
    EXPECT_EQ(testing::count_lines(r.stderr_text), 1u) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find(file), std::string::npos) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find(says), std::string::npos) << r.stderr_text;
    EXPECT_EQ(testing::read_text(dir / "out/scans/scan_000.h5"), earlier);
  };
  for (const char* kind : {"cloud_without_x", "no_tf", "no_mount_frame", "string_on_cloud", "bad_quaternion", "wrong_size_image"})
    ASSERT_EQ(run({"/usr/bin/python3", make_bags().string(), kind, (dir / (std::string(kind) + ".bag")).string()}).exit_code, 0) << kind;
  const auto bag = [&](const char* kind) { return "bag=" + (dir / (std::string(kind) + ".bag")).string(); };
  const std::vector<std::string> no_images = {"--set", "import.images=false", "--in"};
  auto with = [&](std::vector<std::string> v, const std::string& last) {
    v.push_back(last);
    return v;
  };
  refuse(with(no_images, bag("cloud_without_x")), "cloud_without_x.bag", "without an x field");
  refuse(with(no_images, bag("no_tf")), "no_tf.bag", "tf has no transform from base_link to odom_combined");
  refuse(with(no_images, bag("no_mount_frame")), "no_mount_frame.bag", "laser_tilt_mount_link");
  refuse(with(no_images, bag("string_on_cloud")), "string_on_cloud.bag", "carries std_msgs/String, not sensor_msgs/PointCloud2");
  refuse(with(no_images, bag("bad_quaternion")), "bad_quaternion.bag", "non-unit quaternion");
  refuse({"--in", bag("no_tf")}, "no_tf.bag", "no messages on /prosilica/image_rect_color/compressed");
  refuse({"--set", "import.cloud_topic=/velodyne_points", "--in", bag("no_tf")}, "no_tf.bag", "no messages on /velodyne_points");
  refuse({"--set", "import.points=laser_scans", "--set", "import.image_topic=/prosilica/image_rect_color", "--in", bag("wrong_size_image")},
         "wrong_size_image.bag", "is 4x3 but its CameraInfo says 640x480");
  testing::write_text(dir / "text.bag", "not a bag\n");
  refuse({"--in", "bag=" + (dir / "text.bag").string()}, "text.bag", "not a readable ROS 1 bag");

  fs::create_directories(dir / "clouds");
  PointCloud c;
  c.points = {{1, 0, 0}, {0, 1, 0}};
  c.width = 2;
  testing::write_text(dir / "clouds/one.pcd", encode_pcd(c, PcdFormat::Binary));
  testing::write_text(dir / "clouds/two.pcd", encode_pcd(c, PcdFormat::Binary));
  const std::string clouds = "clouds=" + (dir / "clouds").string();
  testing::write_text(dir / "short.txt", "0 0 0 0 0 0 0 1\n");
  refuse({"--in", clouds, "--in", "poses=" + (dir / "short.txt").string()}, "short.txt", "has 1 poses for 2 scans");
  testing::write_text(dir / "long_q.txt", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1 1\n");
  refuse({"--in", clouds, "--in", "poses=" + (dir / "long_q.txt").string()}, "long_q.txt: line 2", "quaternion qx qy qz qw has length");
  testing::write_text(dir / "seven.txt", "0 0 0 0 0 0 1\n0 0 0 0 0 0 1\n");
  refuse({"--in", clouds, "--in", "poses=" + (dir / "seven.txt").string()}, "seven.txt: line 1", "has 7 numbers");
  testing::write_text(dir / "clouds/two.pcd", "# .PCD v0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  refuse({"--in", clouds}, "two.pcd", "x");
  refuse({"--in", clouds, "--in", "bag=" + (dir / "no_tf.bag").string()}, "--in", "give one of bag=FILE or clouds=DIR");
  testing::write_text(dir / "clouds/two.pcd", encode_pcd(c, PcdFormat::Binary));
  testing::write_text(dir / "clouds/one.png", "an image without intrinsics");
  refuse({"--in", clouds}, "one.png", "no intrinsics");
}

}  // namespace
}  // namespace semap
