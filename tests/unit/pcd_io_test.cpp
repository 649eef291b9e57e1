// PCD reading and writing: exact round trips in all three encodings, real files from PCL's
// data set, and malformed files rejected with one line before any large allocation.
#include <gtest/gtest.h>

#include <cmath>

#include "semap/common/error.hpp"
#include "semap/common/pcd_io.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

PointCloud sample_cloud() {
  PointCloud c;
  for (int i = 0; i < 500; ++i) {
    c.points.emplace_back(0.001f * i, -2.5f + 0.01f * float(i % 7), 1e-7f * float(i));
    c.rgb.push_back(pack_rgb(std::uint8_t(i), std::uint8_t(255 - i % 256), std::uint8_t(i * 7)));
    c.normals.emplace_back(0.f, std::sin(0.1f * i), std::cos(0.1f * i));
    c.curvature.push_back(0.0001f * float(i));
    c.labels.push_back(std::uint32_t(i % 11));
    c.flags.push_back(std::uint32_t(i) << 8);
    c.counts.push_back(std::uint32_t(1 + i * 3));
  }
  c.points[3] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  c.width = 500;
  c.sensor_origin = Eigen::Vector3f(1.5f, -0.25f, 1.25f);
  c.sensor_orientation = Eigen::Quaternionf(0.f, 0.f, 0.f, 1.f);
  return c;
}

class PcdTest : public testing::TempDirTest {
 protected:
  std::string error_reading(const std::string& bytes) {
    const auto path = dir / "bad.pcd";
    testing::write_text(path, bytes);
    try {
      read_pcd(path);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path.string());
      return e.problem();
    }
    return "";
  }
};

class PcdRoundTrip : public PcdTest, public ::testing::WithParamInterface<PcdFormat> {};

TEST_P(PcdRoundTrip, PreservesEveryAttributeBitForBit) {
  const PointCloud in = sample_cloud();
  const std::string bytes = encode_pcd(in, GetParam());
  EXPECT_EQ(bytes, encode_pcd(in, GetParam()));  // deterministic
  testing::write_text(dir / "c.pcd", bytes);
  const PointCloud out = read_pcd(dir / "c.pcd");
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (i == 3) {
      EXPECT_TRUE(std::isnan(out.points[i].x()));
      continue;
    }
    EXPECT_EQ(out.points[i], in.points[i]) << i;
    EXPECT_EQ(out.rgb[i], in.rgb[i]) << i;
    EXPECT_EQ(out.normals[i], in.normals[i]) << i;
    EXPECT_EQ(out.curvature[i], in.curvature[i]) << i;
    EXPECT_EQ(out.labels[i], in.labels[i]) << i;
    EXPECT_EQ(out.flags[i], in.flags[i]) << i;
    EXPECT_EQ(out.counts[i], in.counts[i]) << i;
  }
  EXPECT_EQ(out.sensor_origin, in.sensor_origin);
  EXPECT_EQ(out.sensor_orientation.coeffs(), in.sensor_orientation.coeffs());
}

// A sampled map keeps one point per voxel and counts what each voxel received, over several
// clouds and through counts already in them, so a density weighted by the counts is the
// measured clouds'.
TEST(VoxelSampler, CountsThePointsEachKeptPointStandsFor) {
  PointCloud first, second;
  for (int i = 0; i < 10; ++i) first.points.emplace_back(0.005f + 0.01f * float(i), 0.f, 0.f);  // 0.5 to 9.5 cm: voxels [0, 5) and [5, 10) cm
  second.points = {{0.02f, 0.f, 0.f}, {0.5f, 0.f, 0.f}, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN())};
  second.counts = {4, 7, 9};
  VoxelSampler sampler(0.05);
  sampler.add(first);
  sampler.add(second);
  const PointCloud map = sampler.take();
  ASSERT_EQ(map.size(), 3u);
  EXPECT_EQ(map.points[0], first.points[0]);  // the first point to arrive stays
  EXPECT_EQ(map.points[1], first.points[5]);
  EXPECT_EQ(map.points[2], second.points[1]);
  EXPECT_EQ(map.counts, (std::vector<std::uint32_t>{5 + 4, 5, 7}));  // the NaN point is no measurement
  EXPECT_TRUE(sampler.take().empty());
  EXPECT_EQ(voxel_sample(map, 1.0).counts, std::vector<std::uint32_t>{21});
}

// A map voxel seen by several sweeps and poses holds their measurements: with Keep::Mean its
// point is their mean, weighted by the counts the clouds carry, across clouds and within one;
// its colour and normal stay the first point's, and it still counts every point it received.
TEST(VoxelSampler, MeanAveragesEachVoxelsMeasurements) {
  PointCloud first, second;
  first.points = {{0.01f, 0.01f, 0.010f}, {0.03f, 0.01f, 0.030f}, {0.5f, 0.5f, 0.5f}};
  first.rgb = {1, 2, 3};
  second.points = {{0.02f, 0.04f, 0.020f}};
  second.rgb = {4};
  second.counts = {2};
  first.counts = {1, 1, 1};
  VoxelSampler sampler(0.1, VoxelSampler::Keep::Mean);
  sampler.add(first);
  sampler.add(second);
  const PointCloud map = sampler.take();
  ASSERT_EQ(map.size(), 2u);
  EXPECT_NEAR(map.points[0].x(), (0.01 + 0.03 + 2 * 0.02) / 4, 1e-6);
  EXPECT_NEAR(map.points[0].y(), (0.01 + 0.01 + 2 * 0.04) / 4, 1e-6);
  EXPECT_NEAR(map.points[0].z(), (0.010 + 0.030 + 2 * 0.020) / 4, 1e-6);
  EXPECT_EQ(map.points[1], first.points[2]);
  EXPECT_EQ(map.rgb, (std::vector<std::uint32_t>{1, 3}));
  EXPECT_EQ(map.counts, (std::vector<std::uint32_t>{4, 1}));
  sampler.add(second);  // the sampler starts empty again, sums and all
  EXPECT_EQ(sampler.take().points[0], second.points[0]);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PcdRoundTrip,
                         ::testing::Values(PcdFormat::Ascii, PcdFormat::Binary, PcdFormat::BinaryCompressed),
                         [](const auto& info) { return testing::format_name(info.param); });

TEST_F(PcdTest, ReadsDoublesRgbaLabelsAndSkipsOtherFields) {
  testing::write_text(dir / "d.pcd",
                      "# comment\nVERSION .7\nFIELDS label x y z intensity rgba\nSIZE 2 8 8 8 4 4\nTYPE U F F F F U\nCOUNT 1 1 1 1 3 1\n"
                      "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n5 1.5 2.5 3.5 0 0 0 4294901760\n65535 -1 -2 -3 1 1 1 255\n");
  const PointCloud c = read_pcd(dir / "d.pcd");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[0], Eigen::Vector3f(1.5f, 2.5f, 3.5f));
  EXPECT_EQ(c.labels[1], 65535u);
  EXPECT_EQ(c.rgb[0], 0xFF0000u);  // alpha dropped
  EXPECT_EQ(c.rgb[1], 0x0000FFu);
  EXPECT_EQ(c.sensor_orientation.w(), 1.f);  // no VIEWPOINT: identity
}

TEST_F(PcdTest, RejectsTruncatedFiles) {
  PointCloud c = sample_cloud();
  for (PcdFormat f : {PcdFormat::Ascii, PcdFormat::Binary, PcdFormat::BinaryCompressed}) {
    const std::string bytes = encode_pcd(c, f);
    const std::string problem = error_reading(bytes.substr(0, bytes.size() * 2 / 3));
    EXPECT_NE(problem.find("truncated"), std::string::npos) << problem;
  }
}

TEST_F(PcdTest, RejectsLyingHeadersBeforeAllocating) {
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  // 100 million declared points in a file of a few bytes: refused, not allocated.
  EXPECT_NE(error_reading(head + "WIDTH 100000000\nHEIGHT 1\nPOINTS 100000000\nDATA binary\nabc").find("truncated"), std::string::npos);
  EXPECT_NE(error_reading(head + "WIDTH 100000000\nHEIGHT 1\nPOINTS 100000000\nDATA ascii\n1 2 3\n").find("truncated"), std::string::npos);
  std::string compressed = head + "WIDTH 100000000\nHEIGHT 1\nPOINTS 100000000\nDATA binary_compressed\n";
  const std::uint32_t sizes[2] = {4, 1200000000u};
  compressed.append(reinterpret_cast<const char*>(sizes), 8).append("abcd");
  EXPECT_FALSE(error_reading(compressed).empty());
  EXPECT_NE(error_reading(head + "WIDTH 10\nHEIGHT 1\nPOINTS 11\nDATA ascii\n").find("differs from WIDTH x HEIGHT"), std::string::npos);
}

TEST_F(PcdTest, RejectsMalformedHeadersAndData) {
  EXPECT_NE(error_reading("hello world\n").find("not a PCD file"), std::string::npos);
  EXPECT_NE(error_reading("").find("no DATA line"), std::string::npos);
  EXPECT_NE(error_reading("FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n").find("no x, y, z"), std::string::npos);
  EXPECT_NE(error_reading("FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n").find("SIZE has 2 entries"), std::string::npos);
  EXPECT_NE(error_reading("FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n").find("invalid SIZE"), std::string::npos);
  EXPECT_NE(error_reading("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 x\n").find("bad value 'x' for field z"), std::string::npos);
  EXPECT_NE(error_reading("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA lzma\n").find("unknown DATA format"), std::string::npos);
  std::string bytes = encode_pcd(sample_cloud(), PcdFormat::BinaryCompressed);
  for (std::size_t i = bytes.size() - 400; i < bytes.size() - 300; ++i) bytes[i] = char(0xFF);
  EXPECT_NE(error_reading(bytes).find("corrupt binary_compressed data"), std::string::npos);
}

TEST_F(PcdTest, ReadsPclsRealRoomScanAndColourScene) {
  const auto room = testing::mirror_file("PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/tutorials/room_scan1.pcd");
  const auto colour = testing::mirror_file(
      "PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/tutorials/region_growing_rgb_tutorial.pcd");
  const auto labelled = testing::mirror_file("PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/segmentation/mOSD/learn/learn0.pcd");
  if (room.empty() || colour.empty() || labelled.empty()) GTEST_SKIP() << "real-data mirror not found";
  const PointCloud r = read_pcd(room);
  EXPECT_EQ(r.size(), 112586u);  // PCL's NDT tutorial: "Loaded 112586 data points from room_scan1.pcd"
  for (const auto& p : r.points) ASSERT_TRUE(p.allFinite());
  const PointCloud c = read_pcd(colour);
  EXPECT_EQ(c.width, 640u);
  EXPECT_EQ(c.height, 480u);
  ASSERT_TRUE(c.has_rgb());
  std::size_t coloured = 0;
  for (auto v : c.rgb) coloured += v != 0;
  EXPECT_GT(coloured, c.size() / 2);
  const PointCloud l = read_pcd(labelled);
  ASSERT_TRUE(l.has_labels());
  std::size_t table = 0, objects = 0;
  for (auto v : l.labels) {
    table += v >= 1 && v <= 9;
    objects += v >= 20;
  }
  EXPECT_GT(table, 10000u);
  EXPECT_GT(objects, 1000u);
}

}  // namespace
}  // namespace semap
