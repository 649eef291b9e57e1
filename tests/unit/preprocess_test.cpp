// Preprocessing against the generator's truth: outliers removed, surface points kept, normals
// and curvature right on planes and on the ball, results independent of the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "generate_cloud.hpp"
#include "preprocess.hpp"
#include "semap/common/threads.hpp"

namespace semap {
namespace {

namespace pp = preprocess;

struct Scene {
  PointCloud cloud;
  generate_cloud::Truth truth;
};

Scene scene(std::uint64_t seed = 3) {
  Scene s;
  generate_cloud::Params params;
  params.points = 40000;
  params.seed = seed;
  s.cloud = generate_cloud::generate(params, s.truth);
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

TEST(Preprocess, StatisticalFilterRemovesOutliersAndKeepsSurfaces) {
  const Scene s = scene();
  const auto result = pp::statistical_outliers(s.cloud, 20, 1.0);
  std::vector<bool> kept(s.cloud.size(), false);
  for (auto i : result.kept) kept[i] = true;
  std::size_t outliers = 0, outliers_removed = 0, surface = 0, surface_kept = 0;
  for (std::size_t i = 0; i < s.cloud.size(); ++i) {
    if (s.truth.labels[i] == 0) {
      ++outliers;
      outliers_removed += !kept[i];
    } else {
      ++surface;
      surface_kept += kept[i];
    }
  }
  EXPECT_GT(double(outliers_removed) / double(outliers), 0.8);
  EXPECT_GT(double(surface_kept) / double(surface), 0.99);
}

TEST(Preprocess, NormalsFollowTheTrueSurfacesAndFaceTheSensor) {
  Scene s = scene();
  // Surface points only, so each estimate can be compared with its true normal.
  std::vector<std::size_t> surface;
  for (std::size_t i = 0; i < s.cloud.size(); ++i)
    if (s.truth.labels[i] != 0) surface.push_back(i);
  PointCloud cloud = s.cloud.subset(surface);
  pp::estimate_normals(cloud, pp::NormalSearch::Knn, 20, 0);
  std::vector<double> plane_error, plane_curvature, ball_curvature;
  std::size_t facing = 0;
  for (std::size_t j = 0; j < cloud.size(); ++j) {
    const std::size_t i = surface[j];
    const Eigen::Vector3f truth = s.truth.normals[i];
    const double cos_angle = std::clamp(double(cloud.normals[j].dot(truth)), -1.0, 1.0);
    facing += cos_angle > 0;
    if (s.truth.surface_names[s.truth.labels[i] - 1] == "ball") {
      ball_curvature.push_back(cloud.curvature[j]);
    } else {
      plane_error.push_back(std::acos(std::abs(cos_angle)) * 180 / M_PI);
      plane_curvature.push_back(cloud.curvature[j]);
    }
  }
  EXPECT_LT(median(plane_error), 3.0);  // degrees
  EXPECT_GT(double(facing) / double(cloud.size()), 0.98);
  EXPECT_LT(median(plane_curvature), 0.01);
  EXPECT_GT(median(ball_curvature), 2 * median(plane_curvature));
}

TEST(Preprocess, RadiusSearchMarksIsolatedPointsAndRunDropsThem) {
  PointCloud cloud;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) cloud.points.emplace_back(0.01f * i, 0.01f * j, 0.f);
  cloud.points.emplace_back(5.f, 5.f, 5.f);  // alone
  cloud.sensor_origin = Eigen::Vector3f(0, 0, 1);
  pp::Params params;
  params.remove_outliers = false;
  params.normal_search = pp::NormalSearch::Radius;
  params.normal_radius = 0.03;
  pp::Report report;
  const PointCloud out = pp::run(cloud, params, report);
  EXPECT_EQ(report.without_normal, 1u);
  EXPECT_EQ(out.size(), 400u);
  for (const auto& n : out.normals) EXPECT_NEAR(n.z(), 1.f, 1e-5);  // up, towards the sensor
}

TEST(Preprocess, VoxelGridAveragesEachOccupiedVoxel) {
  PointCloud cloud;
  cloud.points = {{0.01f, 0.01f, 0.01f}, {0.03f, 0.03f, 0.03f}, {0.15f, 0.01f, 0.01f}};
  cloud.rgb = {pack_rgb(0, 0, 0), pack_rgb(100, 200, 50), pack_rgb(1, 2, 3)};
  const PointCloud out = pp::voxel_grid(cloud, 0.1);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out.points[0].isApprox(Eigen::Vector3f(0.02f, 0.02f, 0.02f)));
  EXPECT_EQ(out.rgb[0], pack_rgb(50, 100, 25));
  EXPECT_EQ(out.rgb[1], pack_rgb(1, 2, 3));
}

TEST(Preprocess, DropsNonFinitePoints) {
  Scene s = scene();
  s.cloud.points[10] = Eigen::Vector3f(NAN, 0, 0);
  s.cloud.points[20] = Eigen::Vector3f(0, INFINITY, 0);
  pp::Report report;
  const PointCloud out = pp::run(s.cloud, pp::Params{}, report);
  EXPECT_EQ(report.non_finite, 2u);
  for (const auto& p : out.points) ASSERT_TRUE(p.allFinite());
}

TEST(Preprocess, SameResultForOneAndTwoThreads) {
  const Scene s = scene();
  pp::Report report;
  PointCloud one, two;
  {
    const ThreadLimit limit(1);
    one = pp::run(s.cloud, pp::Params{}, report);
  }
  {
    const ThreadLimit limit(2);
    two = pp::run(s.cloud, pp::Params{}, report);
  }
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(one.points, two.points);
  EXPECT_EQ(one.normals, two.normals);
  EXPECT_EQ(one.curvature, two.curvature);
}

// One laser line across a depth edge: a board 1 m away on the left, a wall 3 m away on the right,
// and two beams at the edge that returned between them (veiling). The veils go, and the wall's
// first point behind them; the board's edge point, nearer than its neighbours, stays, and so does
// every other point (a front's edge kept: its measured width is not cut by a beam).
TEST(Preprocess, VeilingPointsAtADepthEdgeAreDropped) {
  PointCloud line;
  line.sensor_origin = Eigen::Vector3f::Zero();
  const int beams = 200, edge = 100;
  for (int b = 0; b < beams; ++b) {
    const double azimuth = (b - edge) * 0.25 * M_PI / 180;
    const Eigen::Vector3d beam(std::cos(azimuth), std::sin(azimuth), 0);
    double range = (b < edge ? 1.0 : 3.0) / beam.x();
    if (b == edge) range = 1.6 / beam.x();  // veils: the footprint on both surfaces
    if (b == edge + 1) range = 2.3 / beam.x();
    line.points.push_back((range * beam).cast<float>());
  }
  const auto kept = pp::unveiled_indices(line, 10.0);
  std::vector<bool> is_kept(std::size_t(beams), false);
  for (auto i : kept) is_kept[i] = true;
  EXPECT_FALSE(is_kept[edge]);
  EXPECT_FALSE(is_kept[edge + 1]);
  EXPECT_FALSE(is_kept[edge + 2]);
  for (int b = 0; b < beams; ++b)
    if (b < edge || b > edge + 2) EXPECT_TRUE(is_kept[std::size_t(b)]) << b;
  EXPECT_EQ(kept.size(), std::size_t(beams - 3));
  // Off, every point stays; on, run() reports what it dropped.
  pp::Params params;
  pp::Report report;
  params.remove_outliers = false;
  params.veiling_min_angle_deg = 10.0;
  pp::run(line, params, report);
  EXPECT_EQ(report.veiling, std::size_t(beams) - kept.size());
}

}  // namespace
}  // namespace semap
