// The exploration loop's parts: paths over the navigation map, the strategies' candidates,
// coverage of a scene's surfaces, and the line charts its picture is drawn with.
#include <gtest/gtest.h>

#include <cmath>

#include "coverage.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/provenance.hpp"
#include "raycaster.hpp"
#include "semap/common/plot.hpp"
#include "strategies.hpp"

namespace semap {
namespace {

using explore::Navigation;

// A 20 x 10 grid of 10 cm cells, all navigable but a wall at x = 10 from y = 0 to 7.
Navigation walled_grid() {
  Navigation nav;
  nav.nx = 20, nav.ny = 10, nav.cell = 0.1;
  nav.navigable.assign(200, 1);
  nav.floor_seen.assign(200, 1);
  for (int y = 0; y < 8; ++y) nav.navigable[nav.index(10, y)] = 0;
  return nav;
}

TEST(Explore, PathsGoRoundTheWallAndNotThroughIt) {
  Navigation nav = walled_grid();
  const auto d = explore::path_distances(nav, nav.centre(5, 2));
  EXPECT_DOUBLE_EQ(d[nav.index(5, 2)], 0.0);
  // Straight ahead within the left half: five cells.
  EXPECT_NEAR(d[nav.index(0, 2)], 0.5, 1e-9);
  // To the other side of the wall: up round its end at y = 8, longer than the 1 m straight line.
  EXPECT_GT(d[nav.index(15, 2)], 1.5);
  EXPECT_TRUE(std::isinf(d[nav.index(10, 2)]));
  // Close the gap: the right half cannot be reached.
  nav.navigable[nav.index(10, 8)] = nav.navigable[nav.index(10, 9)] = 0;
  EXPECT_TRUE(std::isinf(explore::path_distances(nav, nav.centre(5, 2))[nav.index(15, 2)]));
}

TEST(Explore, TheRobotsOwnUnseenDiscSnapsToTheNearestNavigableCell) {
  Navigation nav = walled_grid();
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 8; ++x) nav.navigable[nav.index(x, y)] = 0;  // around the robot: floor not seen yet
  const auto d = explore::path_distances(nav, nav.centre(3, 5), 1.0);
  EXPECT_TRUE(std::isfinite(d[nav.index(8, 5)]));
  EXPECT_TRUE(std::isinf(explore::path_distances(nav, nav.centre(3, 5), 0.3)[nav.index(8, 5)]));  // too far to snap
}

TEST(Explore, NearestFrontierGoesToTheClosestFringeItHasNotScannedFrom) {
  const Navigation nav = walled_grid();
  const auto d = explore::path_distances(nav, nav.centre(2, 2));
  // Fringe beside cell (6, 2) (near) and beside (18, 2) (behind the wall).
  const std::vector<Eigen::Vector3d> fringe = {{0.65, 0.25, 1.0}, {1.85, 0.25, 1.0}};
  Rng rng(1);
  explore::StrategyParams params;
  params.frontier_reach = 0.15;
  auto c = explore::candidates(explore::Strategy::NearestFrontier, nav, d, {}, fringe, {}, params, rng);
  ASSERT_FALSE(c.empty());
  EXPECT_LT(std::abs(c.front().pose.x - 0.65), 0.11);
  for (std::size_t i = 1; i < c.size(); ++i) EXPECT_LE(c[i - 1].path, c[i].path);
  // Once scanned from there, the far frontier is next.
  c = explore::candidates(explore::Strategy::NearestFrontier, nav, d, {}, fringe, {{0.65, 0.25, 0}}, params, rng);
  ASSERT_FALSE(c.empty());
  EXPECT_GT(c.front().pose.x, 1.6);
}

TEST(Explore, ALongDriveDiscountsAViewsScoreWhenAPathDecayIsSet) {
  // Two views: the better one behind the wall (a long way round), a lesser one nearby.
  const Navigation nav = walled_grid();
  const auto d = explore::path_distances(nav, nav.centre(5, 2));
  const std::filesystem::path views = testing::TempDir() + "/path_decay_views.h5";
  {
    H5File f = H5File::create(views);
    f.write<double>("/pose", {1.55, 0.25, 0.0, 0.75, 0.25, 0.0}, {2, 3});
    f.write<double>("/score", {100.0, 60.0}, {2});
    for (const char* name : {"/reward", "/entropy"}) f.write<double>(name, {0.0, 0.0}, {2});
    for (const char* name : {"/fringe_seen", "/occupied_seen"}) f.write<std::int32_t>(name, {0, 0}, {2});
    Provenance p;
    p.artifact_type = "views";
    p.schema_version = 1;
    write_provenance(f, p);
  }
  explore::StrategyParams params;
  Rng rng(1);
  auto first = explore::candidates(explore::Strategy::SurfaceNextBestView, nav, d, views, {}, {}, params, rng);
  ASSERT_EQ(first.size(), 2u);
  EXPECT_NEAR(first.front().pose.x, 1.55, 1e-9);  // score alone: the better view, 1.6 m round the wall
  EXPECT_GT(first.front().path, 1.5);
  params.path_decay = 0.5;  // 100 x exp(-0.5 x 1.6) = 45 against 60 x exp(-0.5 x 0.2) = 54
  first = explore::candidates(explore::Strategy::SurfaceNextBestView, nav, d, views, {}, {}, params, rng);
  ASSERT_EQ(first.size(), 2u);
  EXPECT_NEAR(first.front().pose.x, 0.75, 1e-9);
}

TEST(Explore, RandomCandidatesAreReachableAndTheSeedsOrder) {
  const Navigation nav = walled_grid();
  const auto d = explore::path_distances(nav, nav.centre(2, 2));
  Rng a(7), b(7), c(8);
  const auto x = explore::candidates(explore::Strategy::Random, nav, d, {}, {}, {}, {}, a);
  const auto y = explore::candidates(explore::Strategy::Random, nav, d, {}, {}, {}, {}, b);
  const auto z = explore::candidates(explore::Strategy::Random, nav, d, {}, {}, {}, {}, c);
  ASSERT_EQ(x.size(), y.size());
  EXPECT_EQ(x.size(), 192u);  // every navigable cell
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_EQ(x[i].pose.x, y[i].pose.x);
  EXPECT_NE(x.front().pose.x + x.front().pose.y, z.front().pose.x + z.front().pose.y);
}

// One wall panel 2 m x 1 m (0.7 to 1.7 m up) facing -y at y = 2, its surfaces sampled as seen
// from the 2 x 2 m of floor cells below it.
explore::SurfaceSamples panel_samples(const explore::CoverageParams& params) {
  simulate::Scene scene;
  simulate::Link link;
  link.name = "panel";
  simulate::Visual v;
  v.size = {2.0, 0.02, 1.0};
  v.link_from_visual.translation() = Eigen::Vector3d(0, 2.0, 1.2);
  link.visuals.push_back(v);
  scene.links.push_back(link);
  const simulate::RayCaster caster(scene);
  simulate::FloorGrid grid;
  grid.resolution = 0.1, grid.origin = {-1.0, -1.0}, grid.nx = 20, grid.ny = 20;
  grid.blocked.assign(400, 0);
  return explore::sample_surfaces(scene, caster, simulate::LaserParams{}, grid, std::vector<std::uint8_t>(400, 1), params, 3);
}

TEST(Explore, CoverageCountsPointsOnTheSurfaceNotBesideIt) {
  explore::CoverageParams params;
  const auto samples = panel_samples(params);
  EXPECT_NEAR(samples.area, 2 * (2.0 + 0.04 + 0.02), 0.01);
  // Observable: the front face (towards the robot), not the back; the top and bottom strips are thin.
  ASSERT_GT(samples.observable_count, 600u);
  EXPECT_LT(samples.observable_count, 900u);
  std::vector<Eigen::Vector3f> on, beside;
  for (std::size_t i = 0; i < samples.points.size(); ++i)
    if (samples.observable[i]) on.push_back(samples.points[i]), beside.push_back(samples.points[i] + 0.03f * samples.normals[i]);
  EXPECT_DOUBLE_EQ(explore::coverage(samples, on, params).in_band, 1.0);
  EXPECT_LT(explore::coverage(samples, beside, params).in_band, 0.02);  // only at the edges, where the side faces meet
  on.resize(on.size() / 2);
  EXPECT_NEAR(explore::coverage(samples, on, params).in_band, 0.5, 0.1);
}

TEST(Explore, CoverageIsTimedOnTheSurfacesUpToTheFringeBandNotTheCeiling) {
  // The panel from 0.7 to 1.7 m; the band ends at 1.2 m: the lower half is what runs are timed on.
  explore::CoverageParams params;
  params.max_height = 1.2;
  const auto samples = panel_samples(params);
  EXPECT_NEAR(double(samples.observable_in_band) / double(samples.observable_count), 0.5, 0.05);
  std::vector<Eigen::Vector3f> low, high;
  for (std::size_t i = 0; i < samples.points.size(); ++i)
    if (samples.observable[i]) (samples.points[i].z() <= 1.2f ? low : high).push_back(samples.points[i]);
  const auto below = explore::coverage(samples, low, params), above = explore::coverage(samples, high, params);
  EXPECT_GT(below.in_band, 0.98);
  EXPECT_NEAR(below.all_surfaces, 0.5, 0.05);
  EXPECT_LT(above.in_band, 0.05);  // the row at the band's edge only
  EXPECT_NEAR(above.all_surfaces, 0.5, 0.05);
}

TEST(Plot, ALineChartDrawsItsCurvesInTheirColours) {
  Chart chart{"t", "scans", "coverage (%)", 0, 10, 0, 100, {}, {95}};
  chart.curves.push_back({"a", palette_colour(0), {0, 10}, {0, 100}, 2});
  chart.curves.push_back({"b", palette_colour(1), {0, 10}, {50, 50}, 2});
  const Image image = line_chart(chart, 400, 300);
  ASSERT_EQ(image.width, 400);
  int blue = 0, vermilion = 0;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const auto* p = image.at(u, v);
      blue += p[0] == 0x00 && p[1] == 0x72 && p[2] == 0xB2;
      vermilion += p[0] == 0xD5 && p[1] == 0x5E && p[2] == 0x00;
    }
  EXPECT_GT(blue, 200);
  EXPECT_GT(vermilion, 200);
}

}  // namespace
}  // namespace semap
