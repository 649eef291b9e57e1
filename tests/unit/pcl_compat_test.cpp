// A real client reads what semap writes: PCL's own PCD reader loads semap's files with the
// same values, and semap loads PCL-written files (PCL's default layouts) exactly.
#include <gtest/gtest.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "generate_cloud.hpp"
#include "preprocess.hpp"
#include "semap/common/pcd_io.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

class PclCompat : public testing::TempDirTest, public ::testing::WithParamInterface<PcdFormat> {};

TEST_P(PclCompat, PclLoadsSemapFilesAsPointXYZRGBNormal) {
  PointCloud c;
  for (int i = 0; i < 300; ++i) {
    c.points.emplace_back(0.01f * i, 0.5f, -0.002f * i);
    c.rgb.push_back(pack_rgb(std::uint8_t(i), 20, std::uint8_t(255 - i)));
    c.normals.emplace_back(0.f, 0.f, 1.f);
    c.curvature.push_back(0.001f * i);
  }
  c.sensor_origin = Eigen::Vector3f(1, 2, 3);
  testing::write_text(dir / "c.pcd", encode_pcd(c, GetParam()));
  pcl::PointCloud<pcl::PointXYZRGBNormal> pcl_cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(dir / "c.pcd", pcl_cloud), 0);
  ASSERT_EQ(pcl_cloud.size(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& p = pcl_cloud[i];
    EXPECT_EQ(p.getVector3fMap(), c.points[i]);
    EXPECT_EQ(p.rgba & 0xFFFFFFu, c.rgb[i]);
    EXPECT_EQ(p.getNormalVector3fMap(), c.normals[i]);
    EXPECT_EQ(p.curvature, c.curvature[i]);
  }
  EXPECT_EQ(pcl_cloud.sensor_origin_.head<3>(), c.sensor_origin);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PclCompat,
                         ::testing::Values(PcdFormat::Ascii, PcdFormat::Binary, PcdFormat::BinaryCompressed),
                         [](const auto& info) { return testing::format_name(info.param); });

TEST(PclCompatRead, SemapLoadsPclWrittenFiles) {
  const auto dir = std::filesystem::path(SEMAP_TEST_TMP) / "pcl_written";
  std::filesystem::create_directories(dir);
  pcl::PointCloud<pcl::PointXYZRGBNormal> cloud;
  for (int i = 0; i < 200; ++i) {
    pcl::PointXYZRGBNormal p;
    p.x = 0.1f * i; p.y = -0.2f * i; p.z = 1.f;
    p.r = std::uint8_t(i); p.g = 7; p.b = 9;
    p.normal_x = 1.f; p.normal_y = 0.f; p.normal_z = 0.f;
    p.curvature = 0.5f;
    cloud.push_back(p);
  }
  pcl::io::savePCDFileBinaryCompressed((dir / "c.pcd").string(), cloud);
  pcl::io::savePCDFileBinary((dir / "b.pcd").string(), cloud);  // with PCL's padding fields
  for (const char* name : {"c.pcd", "b.pcd"}) {
    const PointCloud c = read_pcd(dir / name);
    ASSERT_EQ(c.size(), cloud.size()) << name;
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_EQ(c.points[i], cloud[i].getVector3fMap());
      EXPECT_EQ(c.rgb[i], pack_rgb(cloud[i].r, cloud[i].g, cloud[i].b));
      EXPECT_EQ(c.normals[i], cloud[i].getNormalVector3fMap());
      EXPECT_EQ(c.curvature[i], cloud[i].curvature);
    }
  }
  std::filesystem::remove_all(dir);
}

// semap's own kernels against PCL's on the generated scene: the same points survive the
// statistical filter, and the normals and curvature agree.
TEST(PclEquivalence, OutlierRemovalKeepsExactlyPclsPointsAndNormalsAgree) {
  generate_cloud::Params params;
  params.points = 20000;
  params.seed = 4;
  generate_cloud::Truth truth;
  const PointCloud cloud = generate_cloud::generate(params, truth);
  auto pcl_cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : cloud.points) pcl_cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));

  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> filter;
  filter.setInputCloud(pcl_cloud);
  filter.setMeanK(20);
  filter.setStddevMulThresh(1.0);
  pcl::Indices pcl_kept;
  filter.filter(pcl_kept);
  const auto ours = preprocess::statistical_outliers(cloud, 20, 1.0);
  ASSERT_EQ(ours.kept.size(), pcl_kept.size());
  for (std::size_t i = 0; i < pcl_kept.size(); ++i) ASSERT_EQ(ours.kept[i], std::size_t(pcl_kept[i])) << i;

  PointCloud with_normals = cloud;
  preprocess::estimate_normals(with_normals, preprocess::NormalSearch::Knn, 15, 0);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimator;
  estimator.setInputCloud(pcl_cloud);
  estimator.setKSearch(15);
  estimator.setViewPoint(cloud.sensor_origin.x(), cloud.sensor_origin.y(), cloud.sensor_origin.z());
  pcl::PointCloud<pcl::Normal> normals;
  estimator.compute(normals);
  std::size_t agree = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f theirs = normals[i].getNormalVector3fMap();
    agree += with_normals.normals[i].dot(theirs) > std::cos(0.5 * M_PI / 180) &&
             std::abs(with_normals.curvature[i] - normals[i].curvature) < 1e-3f;
  }
  // Equal up to float rounding in PCL's single-precision covariance.
  EXPECT_GT(double(agree) / double(cloud.size()), 0.999);
}

}  // namespace
}  // namespace semap
