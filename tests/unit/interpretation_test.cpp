// Planes, fixtures and fronts (Blodow et al. V-A, V-B) on a synthetic room with known geometry.
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures.hpp"
#include "fronts.hpp"
#include "planes.hpp"
#include "semap/common/geometry.hpp"
#include "semap/common/kdtree.hpp"
#include "synthetic_room.hpp"

namespace semap {
namespace {

using planes::Label;

TEST(Geometry, ConvexHullAndInsideTest) {
  const auto hull = convex_hull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}});
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_NEAR(polygon_area(hull), 1.0, 1e-12);
  EXPECT_TRUE(inside_convex(hull, {0.5, 0.5}));
  EXPECT_FALSE(inside_convex(hull, {1.2, 0.5}));
  EXPECT_TRUE(inside_convex(hull, {1.05, 0.5}, 0.1));
}

TEST(Geometry, MedianAndMadAreRobust) {
  const auto s = median_and_mad({10, 11, 12, 13, 14, 200});
  EXPECT_DOUBLE_EQ(s.median, 12.5);
  EXPECT_DOUBLE_EQ(s.mad, 1.5);
}

TEST(Geometry, EuclideanClustersSplitAtTheTolerance) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 10; ++i) points.emplace_back(0.01f * float(i), 0, 0);
  for (int i = 0; i < 5; ++i) points.emplace_back(1.0f + 0.01f * float(i), 0, 0);
  std::vector<std::uint32_t> all(points.size());
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto clusters = euclidean_clusters(points, all, 0.05, 6);
  ASSERT_EQ(clusters.size(), 1u);  // the 5-point cluster is under the minimum
  EXPECT_EQ(clusters[0].size(), 10u);
}

class Interpretation : public ::testing::TestWithParam<double> {};

TEST_P(Interpretation, PlanesAreFoundAlongTheRoomsAxesAndLabelled) {
  const auto room = testing::synthetic_room(GetParam());
  planes::Report report;
  const auto set = planes::find_planes(room.cloud, planes::Params{}, 1, report);
  // The main axes are the room's, whatever the map frame's yaw.
  const Eigen::Matrix3d room_axes = room.world_from_room.linear();
  for (int k = 0; k < 3; ++k) {
    double best = 0;
    for (int j = 0; j < 3; ++j) best = std::max(best, std::abs(set.axes.col(k).dot(room_axes.col(j))));
    EXPECT_GT(best, std::cos(0.5 * M_PI / 180)) << "axis " << k;
  }
  EXPECT_GT(set.up().z(), 0.999);
  std::map<Label, int> count;
  for (const auto& p : set.planes) ++count[p.label];
  EXPECT_EQ(count[Label::Floor], 1);
  EXPECT_EQ(count[Label::Ceiling], 1);
  EXPECT_EQ(count[Label::Wall], 4);
  EXPECT_EQ(count[Label::CounterTop], 1);
  EXPECT_EQ(count[Label::Table], 1);
  EXPECT_EQ(count[Label::Front], 2);  // the counter's front plane and the side panel
  for (const auto& p : set.planes)
    if (p.label == Label::Table) EXPECT_NEAR(p.centroid.z(), testing::SyntheticRoom::kTableHeight, 0.005);
  EXPECT_TRUE(report.found_floor);
  EXPECT_TRUE(report.found_ceiling);
}

TEST_P(Interpretation, HandlesAndKnobsInFrontOfTheFrontsAndNothingElse) {
  const auto room = testing::synthetic_room(GetParam());
  planes::Report pr;
  const auto set = planes::find_planes(room.cloud, planes::Params{}, 1, pr);
  fixtures::Report fr;
  const auto found = fixtures::find_fixtures(room.cloud, set, fixtures::Params{}, 1, fr);
  ASSERT_EQ(found.handles.size(), 2u);  // not the shelf board beside the side panel
  for (const auto& truth : room.handle_centre) {
    const Eigen::Vector3d centre = room.world_from_room * truth;
    double best = 1e9;
    for (const auto& h : found.handles) best = std::min(best, (h.centre() - centre).norm());
    EXPECT_LT(best, 0.01);
  }
  for (const auto& h : found.handles) EXPECT_NEAR(h.length(), 0.20, 0.02);
  ASSERT_EQ(found.knobs.size(), 1u);
  EXPECT_LT((found.knobs[0].centre - room.world_from_room * room.knob_centre).norm(), 0.01);
  EXPECT_NEAR(found.knobs[0].radius, 0.02, 0.01);
}

TEST_P(Interpretation, FrontsOfDifferentColoursAreSeparateRectangles) {
  const auto room = testing::synthetic_room(GetParam());
  planes::Report pr;
  const auto set = planes::find_planes(room.cloud, planes::Params{}, 1, pr);
  fixtures::Report fr;
  const auto found = fixtures::find_fixtures(room.cloud, set, fixtures::Params{}, 1, fr);
  fronts::Report report;
  const auto hypotheses = fronts::find_fronts(room.cloud, set, found, fronts::Params{}, report);
  // Two handles and a knob: the knob sits on the blue front, so that region has two fixtures.
  ASSERT_EQ(hypotheses.size(), 2u);
  for (const auto& h : hypotheses) {
    EXPECT_NEAR(h.width(), 1.0, 0.03);
    EXPECT_NEAR(h.height(), testing::SyntheticRoom::kFrontHigh - testing::SyntheticRoom::kFrontLow, 0.03);
  }
  const bool first_is_red = (hypotheses[0].corners[0] - room.world_from_room * Eigen::Vector3d(0.5, 0.6, 0.1)).norm() < 0.05 ||
                            (hypotheses[0].corners[1] - room.world_from_room * Eigen::Vector3d(0.5, 0.6, 0.1)).norm() < 0.05;
  const auto& blue = hypotheses[first_is_red ? 1 : 0];
  EXPECT_EQ(blue.fixtures.size(), 2u);
  EXPECT_TRUE(blue.ambiguous);  // one region, two fixtures: one front with two, or two fronts alike
  EXPECT_FALSE(hypotheses[first_is_red ? 0 : 1].ambiguous);
  EXPECT_TRUE(report.used_colour);
}

INSTANTIATE_TEST_SUITE_P(Yaw, Interpretation, ::testing::Values(0.0, 0.35));

TEST(Fronts, SameColourFrontsAreOneAmbiguousRegion) {
  const auto room = testing::one_colour_room();
  planes::Report pr;
  const auto set = planes::find_planes(room.cloud, planes::Params{}, 1, pr);
  fixtures::Report fr;
  const auto found = fixtures::find_fixtures(room.cloud, set, fixtures::Params{}, 1, fr);
  fronts::Report report;
  const auto hypotheses = fronts::find_fronts(room.cloud, set, found, fronts::Params{}, report);
  ASSERT_EQ(hypotheses.size(), 1u);
  EXPECT_TRUE(hypotheses[0].ambiguous);
  EXPECT_EQ(hypotheses[0].fixtures.size(), 3u);
  EXPECT_NEAR(hypotheses[0].width(), 2.0, 0.03);
}

TEST(Fronts, ColourRegionsFollowTheColours) {
  PointCloud c;
  Rng rng(3);
  testing::add_rectangle(c, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.02, pack_rgb(200, 200, 200), rng, 0.0);
  testing::add_rectangle(c, {1.02, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.02, pack_rgb(40, 40, 40), rng, 0.0);
  std::size_t regions = 0;
  const auto labels = fronts::colour_regions(c, fronts::Params{}, 100, regions);
  EXPECT_EQ(regions, 2u);
  EXPECT_NE(labels.front(), labels.back());
  EXPECT_NE(labels.front(), 0u);
}

TEST(Fixtures, TwoBarsSideBySideAreTwoHandles) {
  // A double door's handles 5 cm apart form one cluster, no single line.
  auto room = testing::synthetic_room();
  Rng rng(4);
  for (double y : {3.375, 3.425})
    for (double z = 0.3; z <= 0.6001; z += 0.01)
      for (double dy : {-0.005, 0.005}) {
        room.cloud.points.push_back((room.world_from_room * Eigen::Vector3d(4.04 + rng.normal(0, 0.002), y + dy, z)).cast<float>());
        room.cloud.normals.push_back(Eigen::Vector3f::UnitX());
        room.cloud.rgb.push_back(0);
      }
  planes::Report pr;
  const auto set = planes::find_planes(room.cloud, planes::Params{}, 1, pr);
  fixtures::Report fr;
  const auto found = fixtures::find_fixtures(room.cloud, set, fixtures::Params{}, 1, fr);
  int on_panel = 0;
  for (const auto& h : found.handles) {
    const Eigen::Vector3d centre = room.world_from_room.inverse() * h.centre();
    if (std::abs(centre.x() - 4.04) > 0.02) continue;
    ++on_panel;
    EXPECT_NEAR(h.length(), 0.30, 0.02);
    EXPECT_NEAR(centre.z(), 0.45, 0.01);
  }
  EXPECT_EQ(on_panel, 2);
}

// A bar on the side panel seen in pieces (gaps of 5 cm, a knob-sized piece between two of them,
// the pieces' own directions a degree or two off): one handle. Two bars on one line 26 cm apart,
// a wide drawer's pair: two.
// `slants`: per piece, how far it leans across per 10 cm (none given: a small random slant).
std::vector<fixtures::Handle> panel_handles(const std::vector<std::pair<double, double>>& pieces, const std::vector<double>& slants = {}) {
  auto room = testing::synthetic_room();
  Rng rng(5);
  for (std::size_t piece = 0; piece < pieces.size(); ++piece) {
    const auto [z0, z1] = pieces[piece];
    const double drawn = rng.normal(0, 0.004), tilt = piece < slants.size() ? slants[piece] : drawn;
    for (double z = z0; z <= z1 + 1e-9; z += 0.01)
      for (double dy : {-0.005, 0.005}) {
        room.cloud.points.push_back((room.world_from_room * Eigen::Vector3d(4.04 + rng.normal(0, 0.002), 3.4 + dy + tilt * (z - z0) / 0.1, z)).cast<float>());
        room.cloud.normals.push_back(Eigen::Vector3f::UnitX());
        room.cloud.rgb.push_back(0);
      }
  }
  planes::Report pr;
  const auto set = planes::find_planes(room.cloud, planes::Params{}, 1, pr);
  fixtures::Report fr;
  const auto found = fixtures::find_fixtures(room.cloud, set, fixtures::Params{}, 1, fr);
  std::vector<fixtures::Handle> on_panel;
  for (const auto& h : found.handles)
    if (std::abs((room.world_from_room.inverse() * h.centre()).x() - 4.04) <= 0.02) on_panel.push_back(h);
  return on_panel;
}

TEST(Fixtures, PiecesOfOneBarAreOneHandleTwoBarsApartAreTwo) {
  const auto one = panel_handles({{0.20, 0.36}, {0.41, 0.44}, {0.49, 0.66}});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0].length(), 0.46, 0.03);
  EXPECT_EQ(panel_handles({{0.20, 0.32}, {0.58, 0.71}}).size(), 2u);  // below the shelf board's edge at 0.8 m
}

// A bar far from every standpoint is crossed by a few laser lines: fragments smaller than a
// cluster, 6 cm apart. Three or more in a line are a bar; two are not (as likely noise).
TEST(Fixtures, ABarSeenInFragmentsIsOneHandle) {
  const auto sparse = panel_handles({{0.20, 0.21}, {0.27, 0.28}, {0.34, 0.35}, {0.41, 0.42}, {0.48, 0.49}});
  ASSERT_EQ(sparse.size(), 1u);
  EXPECT_NEAR(sparse[0].length(), 0.29, 0.02);
  EXPECT_NEAR(sparse[0].centre().z(), 0.345, 0.02);
  EXPECT_TRUE(panel_handles({{0.20, 0.21}, {0.27, 0.28}}).empty());
}

// A short piece of a bar leans by degrees (its ends lie anywhere within the line tolerance): a
// knob-sized piece 9 cm past its end on the bar's true line is off its extrapolated line by
// more than the line's band, and still a piece of the bar.
TEST(Fixtures, AKnobSizedPieceOnAShortLeaningPiecesLineIsPartOfTheBar) {
  const auto bar = panel_handles({{0.30, 0.43}, {0.52, 0.55}}, {0.022, 0.0});
  ASSERT_EQ(bar.size(), 1u);
  EXPECT_NEAR(bar[0].length(), 0.25, 0.03);
}

// An upright bar whose points lean 8 degrees (1.4 cm per 10 cm: a noisy scan's) is kept, upright about its
// centre: a door's bar 3 cm from its gap leaning so reached over the gap in the camera's walk.
TEST(Fixtures, ABarLeaningWithinTheToleranceIsPutUpright) {
  const auto bar = panel_handles({{0.30, 0.60}}, {0.014});
  ASSERT_EQ(bar.size(), 1u);
  const auto room = testing::synthetic_room();
  const Eigen::Vector3d a = room.world_from_room.inverse() * bar[0].a, b = room.world_from_room.inverse() * bar[0].b;
  EXPECT_NEAR(a.y(), b.y(), 1e-6);
  EXPECT_NEAR(0.5 * (a.y() + b.y()), 3.4 + 0.5 * 0.014 * 3, 0.005);
  EXPECT_NEAR(std::abs(b.z() - a.z()), 0.30, 0.03);
}

// Points facing +y as the fronts, in the room's frame.
void add_front_facing_points(testing::SyntheticRoom& room, const std::vector<Eigen::Vector3d>& at) {
  for (const auto& p : at) {
    room.cloud.points.push_back((room.world_from_room * p).cast<float>());
    room.cloud.normals.push_back(Eigen::Vector3f::UnitY());
    room.cloud.rgb.push_back(0);
  }
  room.cloud.width = std::uint32_t(room.cloud.size());
}

// Such points a single laser point reached each (a sampled map's count).
void add_single_beam_points(testing::SyntheticRoom& room, const std::vector<Eigen::Vector3d>& at) {
  add_front_facing_points(room, at);
  room.cloud.counts.resize(room.cloud.size(), 1);
}

// The handles whose centre is within 2 cm of height z in the room.
std::vector<fixtures::Handle> handles_at_height(const fixtures::FixtureSet& set, const testing::SyntheticRoom& room, double z) {
  std::vector<fixtures::Handle> out;
  for (const auto& h : set.handles)
    if (std::abs((room.world_from_room.inverse() * h.centre()).z() - z) <= 0.02) out.push_back(h);
  return out;
}

fixtures::FixtureSet room_fixtures(const testing::SyntheticRoom& room, const fixtures::Params& params) {
  planes::Report pr;
  const auto set = planes::find_planes(room.cloud, planes::Params{}, 1, pr);
  fixtures::Report fr;
  return fixtures::find_fixtures(room.cloud, set, params, 1, fr);
}

// A short bar seen from afar in a dozen points: its ends' points lie farther apart than its
// middle's, so it spans 9 cm between its 5th and 95th percentiles (seed 7's wide drawer's
// 16 cm bar: 9.6 cm), too long for a knob. It is a 14 cm bar, not an unclassified blob.
TEST(Fixtures, AFewPointsOfAShortBarAreABar) {
  auto room = testing::synthetic_room();
  std::vector<double> along = {0.80, 0.94};
  for (double x = 0.825; x <= 0.9151; x += 0.01) along.push_back(x);
  Rng rng(9);
  std::vector<Eigen::Vector3d> bar;
  for (double x : along) bar.emplace_back(x, testing::SyntheticRoom::kFrontY + 0.04, 0.4 + rng.normal(0, 0.003));
  add_front_facing_points(room, bar);
  const auto found = room_fixtures(room, fixtures::Params{});
  const auto bars = handles_at_height(found, room, 0.4);
  ASSERT_EQ(bars.size(), 1u);
  EXPECT_NEAR(bars[0].length(), 0.14, 0.01);
  EXPECT_NEAR((room.world_from_room.inverse() * bars[0].centre()).x(), 0.87, 0.01);
  for (const auto& k : found.knobs) EXPECT_GT((room.world_from_room.inverse() * k.centre - Eigen::Vector3d(0.87, 0, 0.4)).norm(), 0.3);
}

// A short piece's points scatter across its band (a thin bar seen by slightly misaligned
// scans): its direction is its points' own line, not that of the two RANSAC drew, which may
// lean by twice the line tolerance over their distance (11 degrees on a 10 cm piece) and then
// keeps the bar's other piece from joining it.
TEST(Fixtures, AShortBarsDirectionIsItsPointsLine) {
  auto room = testing::synthetic_room();
  Rng rng(10);
  std::vector<Eigen::Vector3d> bar;
  for (double x = 0.80; x <= 0.9101; x += 0.0025) bar.emplace_back(x, testing::SyntheticRoom::kFrontY + 0.04, 0.4 + rng.uniform(-0.006, 0.006));
  add_front_facing_points(room, bar);
  const auto bars = handles_at_height(room_fixtures(room, fixtures::Params{}), room, 0.4);
  ASSERT_EQ(bars.size(), 1u);
  const Eigen::Vector3d along = room.world_from_room.linear().inverse() * (bars[0].b - bars[0].a);
  EXPECT_LT(std::abs(along.normalized().z()), std::sin(3.0 * M_PI / 180));
}

// A counter top's inliers stop short of its edge where the normals bend (on seed 7's map, 6 to
// 10 cm from the edge face's points over one drawer); its hull reaches the edge face it was
// measured to (semap-planes). That face, 3.5 cm in front of the fronts and within the top's
// thickness below it, is the counter top's edge, not a bar.
TEST(Fixtures, ACounterTopsEdgeFaceUnderItsHullIsNoBar) {
  auto room = testing::synthetic_room();
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < room.cloud.size(); ++i)
    if (room.cloud.rgb[i] != pack_rgb(60, 60, 60)) keep.push_back(i);
  room.cloud = room.cloud.subset(keep);
  PointCloud added;
  Rng rng(11);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const double top = testing::SyntheticRoom::kCounterHeight, edge = testing::SyntheticRoom::kFrontY + 0.035;
  testing::add_rectangle(added, {0.5, 0, top}, 2.0 * X, edge * Y, Z, 0.02, pack_rgb(60, 60, 60), rng, 0.0);
  testing::add_rectangle(added, {0.5, edge, top - 0.035}, 2.0 * X, 0.03 * Z, Y, 0.01, pack_rgb(60, 60, 60), rng, 0.0);  // its edge face
  testing::add_rectangle(added, {2.5, testing::SyntheticRoom::kFrontY, 0.1}, 0.5 * X, 1.7 * Z, Y, 0.02, pack_rgb(190, 50, 40), rng, 0.0);  // a tall front
  for (std::size_t i = 0; i < added.size(); ++i) {
    const Eigen::Vector3d p = added.points[i].cast<double>();
    if (std::abs(p.z() - top) < 1e-4 && p.x() >= 0.95 && p.x() <= 1.25 && p.y() > edge - 0.1) continue;  // the top's points 10 cm short of its edge
    room.cloud.points.push_back((room.world_from_room * p).cast<float>());
    room.cloud.normals.push_back((room.world_from_room.linear() * added.normals[i].cast<double>()).cast<float>());
    room.cloud.rgb.push_back(added.rgb[i]);
  }
  room.cloud.width = std::uint32_t(room.cloud.size());
  const auto found = room_fixtures(room, fixtures::Params{});
  EXPECT_EQ(handles_at_height(found, room, 0.7).size(), 2u);      // the room's bars
  EXPECT_TRUE(handles_at_height(found, room, top - 0.02).empty());  // none along the edge face
}

// In a sampled map a knob's voxels are hit by many beams; a handful of single-beam range
// outliers 3 cm in front of a front (a grazing view of a tall door) stand for one each.
TEST(Fixtures, AFewLoneRangeOutliersInFrontOfAFrontAreNoKnob) {
  auto room = testing::synthetic_room();
  room.cloud.counts.assign(room.cloud.size(), 4);  // every voxel of the room's surfaces: 4 beams
  Rng rng(6);
  std::vector<Eigen::Vector3d> strays;
  for (int k = 0; k < 6; ++k)
    strays.emplace_back(0.8 + rng.uniform(-0.02, 0.02), testing::SyntheticRoom::kFrontY + 0.03, 0.4 + rng.uniform(-0.02, 0.02));
  add_single_beam_points(room, strays);
  fixtures::Params without;
  without.knob_min_measurements = 0;
  const auto found = room_fixtures(room, fixtures::Params{}).knobs;
  ASSERT_EQ(found.size(), 1u);  // the room's own knob, 13 points of 4 beams each
  EXPECT_LT((found[0].centre - room.world_from_room * room.knob_centre).norm(), 0.01);
  EXPECT_EQ(room_fixtures(room, without).knobs.size(), 2u);  // by its shape alone the outliers' cluster is a knob
}

// Two of an oven's knobs 12 cm apart, 3 cm in front of a front, with a few range-noise points
// scattered between them that chain them into one cluster about as long as wide: two knobs,
// each where it is, and no bar.
TEST(Fixtures, KnobsChainedByNoiseIntoABlobAreKnobsNotABar) {
  auto room = testing::synthetic_room();
  const double y = testing::SyntheticRoom::kFrontY + 0.03, z = 0.55;
  std::vector<Eigen::Vector3d> knobs;
  for (int k = 0; k < 2; ++k)
    for (double dx = -0.02; dx <= 0.0201; dx += 0.01)
      for (double dz = -0.02; dz <= 0.0201; dz += 0.01)
        if (dx * dx + dz * dz <= 0.02 * 0.02 + 1e-9) knobs.emplace_back(0.8 + 0.12 * k + dx, y, z + dz);
  const std::vector<Eigen::Vector3d> noise = {{0.84, y, z + 0.04}, {0.86, y, z + 0.07}, {0.88, y, z + 0.04},
                                              {0.84, y, z - 0.04}, {0.86, y, z - 0.07}, {0.88, y, z - 0.04}};
  add_front_facing_points(room, knobs);
  add_front_facing_points(room, noise);
  const auto found = room_fixtures(room, fixtures::Params{});
  EXPECT_TRUE(handles_at_height(found, room, z).empty());
  std::vector<double> at;
  for (const auto& knob : found.knobs) {
    const Eigen::Vector3d centre = room.world_from_room.inverse() * knob.centre;
    if (std::abs(centre.z() - z) < 0.03) at.push_back(centre.x());
  }
  std::sort(at.begin(), at.end());
  ASSERT_EQ(at.size(), 2u);
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(at[std::size_t(k)], 0.8 + 0.12 * k, 0.015);
}

// The room as a sampled map: each surface point stands for `surface` laser points, the bars'
// and the knob's for `fixture`.
testing::SyntheticRoom counted_room(std::uint32_t surface, std::uint32_t fixture) {
  auto room = testing::synthetic_room();
  room.cloud.counts.assign(room.cloud.size(), surface);
  for (std::size_t i = 0; i < room.cloud.size(); ++i)
    if (room.cloud.rgb[i] == pack_rgb(30, 30, 30)) room.cloud.counts[i] = fixture;
  return room;
}

// A row of single-beam noise 3 cm in front of the fronts at height z, from x0 to x1, every 1.5 cm.
void add_noise_row(testing::SyntheticRoom& room, double x0, double x1, double z, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector3d> row;
  for (double x = x0; x <= x1 + 1e-4; x += 0.015)
    row.emplace_back(x, testing::SyntheticRoom::kFrontY + 0.03 + rng.normal(0, 0.003), z + rng.normal(0, 0.003));
  add_single_beam_points(room, row);
}

// A far scan's range noise reaches past a front's own voxel layer along its scan lines: a row
// of voxels a beam or two reached, 3 cm in front of the front, is a bar by its shape; the room's
// bars are seen from the front's poses (here 4 laser points per voxel against its 10).
TEST(Fixtures, ARowOfSingleBeamNoiseInFrontOfAFrontIsNoBar) {
  auto room = counted_room(10, 4);
  add_noise_row(room, 0.7, 0.9, 0.4, 7);
  fixtures::Params without;
  without.min_relative_support = without.min_point_support = 0;
  const auto found = room_fixtures(room, fixtures::Params{}).handles;
  ASSERT_EQ(found.size(), 2u);  // the room's two bars
  for (const auto& h : found) EXPECT_GT((room.world_from_room.inverse() * h.centre()).z(), 0.6);
  EXPECT_EQ(room_fixtures(room, without).handles.size(), 3u);  // by its shape alone the row is a bar
}

// The same noise in a row between two bars chains them into one cluster: a line through both
// and the row is one bar 1.2 m long by its shape, and its points stand for enough laser points
// on the whole to pass the bar's support. The line is drawn through the points many beams hit
// (seed 5's fronts: about 20 laser points per voxel, its bars 8).
TEST(Fixtures, SingleBeamNoiseBetweenTwoBarsDoesNotJoinThem) {
  auto room = counted_room(20, 8);
  add_noise_row(room, 1.11, 1.89, 0.7, 8);
  fixtures::Params without;
  without.min_point_support = 0;
  const auto joined = room_fixtures(room, without).handles;
  ASSERT_EQ(joined.size(), 1u);
  EXPECT_GT(joined[0].length(), 1.0);
  const auto found = room_fixtures(room, fixtures::Params{}).handles;
  ASSERT_EQ(found.size(), 2u);
  for (const auto& h : found) {
    EXPECT_NEAR(h.length(), 0.2, 0.02);
    const double to_nearest = std::min((h.centre() - room.world_from_room * room.handle_centre[0]).norm(),
                                       (h.centre() - room.world_from_room * room.handle_centre[1]).norm());
    EXPECT_LT(to_nearest, 0.02);
  }
}

// A tilting laser's scan lines cross a front obliquely; its single beams' noise chained along one is a slanted bar,
// while handles are mounted level or upright. A row as dense as the room's bars leaning 30 degrees is none; leaning 8
// degrees (the error of a short bar's measured direction) it is a bar.
TEST(Fixtures, ABarLeaningOffItsFrontsAxesIsNoHandle) {
  const auto bars_of_a_row_leaning = [](double degrees, double max_tilt) {
    auto room = counted_room(10, 4);
    std::vector<Eigen::Vector3d> row;
    for (double t = 0; t <= 0.2 + 1e-9; t += 0.01)
      row.emplace_back(0.7 + t * std::cos(degrees * M_PI / 180), testing::SyntheticRoom::kFrontY + 0.04,
                       0.35 + t * std::sin(degrees * M_PI / 180));
    add_front_facing_points(room, row);
    room.cloud.counts.resize(room.cloud.size(), 4);
    fixtures::Params params;
    params.max_handle_tilt_deg = max_tilt;
    return handles_at_height(room_fixtures(room, params), room, 0.35 + 0.1 * std::sin(degrees * M_PI / 180));
  };
  EXPECT_EQ(bars_of_a_row_leaning(30, 90).size(), 1u);  // by its shape a bar
  EXPECT_TRUE(bars_of_a_row_leaning(30, fixtures::Params{}.max_handle_tilt_deg).empty());
  EXPECT_EQ(bars_of_a_row_leaning(8, fixtures::Params{}.max_handle_tilt_deg).size(), 1u);
}

// The fronts' grazing range noise, a sparse layer 3 cm in front of them (each point a single
// beam's; seed 8's 6 m of fronts under the UTM-30LX preset: 170 points per m2 of its plane), holds
// the bars too: as a plane it would take their points, and they are found through it, with none
// of its points a fixture. The room's fronts are a third as long: so are the planes' minimum
// sizes, and the layer is denser (260 per m2) to hold together as one part over less area.
TEST(Fixtures, BarsAreFoundThroughTheirFrontsGrazingRangeNoise) {
  auto room = counted_room(10, 4);
  Rng rng(14);
  std::vector<Eigen::Vector3d> scatter;
  for (int k = 0; k < 400; ++k)
    scatter.emplace_back(rng.uniform(0.5, 2.5), testing::SyntheticRoom::kFrontY + 0.035 + rng.normal(0, 0.008),
                         rng.uniform(testing::SyntheticRoom::kFrontLow, testing::SyntheticRoom::kFrontHigh));
  add_single_beam_points(room, scatter);
  auto fixtures_with = [&](double scatter_reach) {
    planes::Params params;
    params.scatter_reach = scatter_reach;
    params.min_inliers = params.min_cluster = 500 / 3;
    planes::Report pr;
    const auto set = planes::find_planes(room.cloud, params, 1, pr);
    fixtures::Report fr;
    return fixtures::find_fixtures(room.cloud, set, fixtures::Params{}, 1, fr);
  };
  EXPECT_LT(fixtures_with(0.0).handles.size(), 2u);
  const auto found = fixtures_with(planes::Params{}.scatter_reach);
  ASSERT_EQ(found.handles.size(), 2u);
  for (const auto& h : found.handles) {
    const double to_nearest = std::min((h.centre() - room.world_from_room * room.handle_centre[0]).norm(),
                                       (h.centre() - room.world_from_room * room.handle_centre[1]).norm());
    EXPECT_LT(to_nearest, 0.02);
  }
  EXPECT_EQ(found.knobs.size(), 1u);  // the room's own knob
}

}  // namespace
}  // namespace semap
