// Planes, fixtures and fronts (Blodow et al. V-A, V-B) on a synthetic room with known geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "fixtures.hpp"
#include "fronts.hpp"
#include "outline_ends.hpp"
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
  without.min_relative_support = 0;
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

TEST(Planes, AllPointsOnOnePlaneGiveOnePlaneAndNoRoom) {
  PointCloud c;
  Rng rng(2);
  testing::add_rectangle(c, {0, 0, 1}, {2, 0, 0}, {0, 2, 0}, {0, 0, 1}, 0.03, 0, rng, 0.002);
  planes::Report report;
  const auto set = planes::find_planes(c, planes::Params{}, 1, report);
  ASSERT_EQ(set.planes.size(), 1u);
  EXPECT_EQ(set.planes[0].label, Label::Floor);  // the only, lowest upward surface
  EXPECT_FALSE(report.found_ceiling);
  EXPECT_NEAR(set.planes[0].area, 4.0, 0.1);
}

// Range noise runs along the beams, which cross a horizontal surface nearly horizontally: a
// table top whose points are spread 6 mm (sigma) along x ends where its density halves, not
// where its farthest points lie (about 2 cm past); its y ends, not spread, stay where they are.
TEST(Planes, AHorizontalSurfaceEndsWhereItsDensityHalvesNotWhereItsNoiseReaches) {
  PointCloud c;
  Rng rng(3);
  testing::add_rectangle(c, {0, 0, 0.75}, {1.2, 0, 0}, {0, 0.8, 0}, {0, 0, 1}, 0.007, 0, rng, 0.001);
  for (auto& p : c.points) p.x() += float(rng.normal(0, 0.006));
  auto extents = [&](bool half_density) {
    planes::Params params;
    params.half_density_ends = half_density;
    planes::Report report;
    const auto set = planes::find_planes(c, params, 1, report);
    EXPECT_EQ(set.planes.size(), 1u);
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
    const PlaneFrame frame = set.planes.at(0).frame(set.up());
    for (const auto& q : set.planes.at(0).hull) {
      const Eigen::Vector3d w = frame.from_plane(q);
      lo = lo.cwiseMin(w.head<2>()), hi = hi.cwiseMax(w.head<2>());
    }
    return Eigen::Vector2d(hi - lo);
  };
  const Eigen::Vector2d extreme = extents(false), half = extents(true);
  EXPECT_GT(extreme.x(), 1.2 + 0.025);  // about 3 sigma past each end
  EXPECT_NEAR(half.x(), 1.2, 0.01);
  EXPECT_NEAR(half.y(), 0.8, 0.006);
  EXPECT_NEAR(extreme.y(), 0.8, 0.006);
}

// One stray point 2 cm past a blurred edge's last points (seed 0's table: 1.5 cm) is where the
// density search starts from; the step it looks for is then further in than a blurred step is
// long, unless the search starts where the density leaves the noise floor.
TEST(Planes, AStrayPointPastABlurredEdgeDoesNotHoldTheEndOut) {
  PointCloud c;
  Rng rng(3);
  testing::add_rectangle(c, {0, 0, 0.75}, {1.2, 0, 0}, {0, 0.8, 0}, {0, 0, 1}, 0.007, 0, rng, 0.001);
  for (auto& p : c.points) p.x() += float(rng.normal(0, 0.006));
  float last = -1e9f;
  for (const auto& p : c.points) last = std::max(last, p.x());
  c.points.emplace_back(last + 0.02f, 0.4f, 0.75f);
  c.normals.emplace_back(0, 0, 1);
  c.rgb.push_back(0);
  planes::Params params;
  planes::Report report;
  const auto set = planes::find_planes(c, params, 1, report);
  ASSERT_EQ(set.planes.size(), 1u);
  double lo = 1e9, hi = -1e9;
  const PlaneFrame frame = set.planes[0].frame(set.up());
  for (const auto& q : set.planes[0].hull) lo = std::min(lo, frame.from_plane(q).x()), hi = std::max(hi, frame.from_plane(q).x());
  EXPECT_NEAR(lo, 0.0, 0.006);
  EXPECT_NEAR(hi, 1.2, 0.006);
}

// The normal sphere's axes follow every vertical face, the room's directions only the walls: with
// a large front turned 1.2 degrees (more vertical points than the walls have) the axes are off,
// and a 2.5 m table aligned with the walls, its long edges blurred by range noise, must be cut
// along the walls' directions (a cut along the axes leaves its corners past its edges).
TEST(Planes, AHorizontalSurfaceIsCutAlongTheWallsDirectionsNotTheNormalSpheresAxes) {
  PointCloud c;
  Rng rng(5);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  testing::add_rectangle(c, {0, 0, 0}, 5 * X, 4 * Y, Z, 0.04, 0, rng, 0.002);    // floor
  testing::add_rectangle(c, {0, 0, 0}, 5 * X, 2.6 * Z, Y, 0.04, 0, rng, 0.002);  // walls
  testing::add_rectangle(c, {0, 0, 0}, 4 * Y, 2.6 * Z, X, 0.04, 0, rng, 0.002);
  const double turn = 1.2 * M_PI / 180;
  const Eigen::Vector3d along(std::cos(turn), std::sin(turn), 0), facing(std::sin(turn), -std::cos(turn), 0);
  testing::add_rectangle(c, {1, 3.6, 0.1}, 3 * along, 1.2 * Z, facing, 0.01, 0, rng, 0.002);  // the turned front
  const std::size_t table_from = c.size();
  testing::add_rectangle(c, {1.2, 1.5, 0.75}, 2.5 * X, 0.8 * Y, Z, 0.007, 0, rng, 0.001);
  for (std::size_t i = table_from; i < c.size(); ++i) c.points[i].y() += float(rng.normal(0, 0.006));
  planes::Params params;
  planes::Report report;
  const auto set = planes::find_planes(c, params, 1, report);
  const double axes_off = std::acos(std::min(1.0, std::abs(set.axes.col(0).dot(X)) > std::abs(set.axes.col(0).dot(Y)) ? std::abs(set.axes.col(0).dot(X))
                                                                                                                        : std::abs(set.axes.col(0).dot(Y))));
  ASSERT_GT(axes_off, 0.3 * M_PI / 180);  // else this scene does not test the cut
  const auto table = set.with_label(planes::Label::Table);
  ASSERT_EQ(table.size(), 1u);
  const auto& top = set.planes[std::size_t(table.front())];
  const PlaneFrame frame = top.frame(set.up());
  double lo = 1e9, hi = -1e9;
  for (const auto& q : top.hull) lo = std::min(lo, frame.from_plane(q).y()), hi = std::max(hi, frame.from_plane(q).y());
  EXPECT_NEAR(hi - lo, 0.8, 0.01);
}

// The registered map keeps one point per 3 cm voxel: a voxel past the edge that one stray point
// reached holds a point as much as a voxel on the top, so the density only halves there when
// the points are weighted by what their voxels received.
TEST(Planes, ASampledMapsSurfaceEndsWhereTheMeasuredDensityHalves) {
  PointCloud measured;
  Rng rng(3);
  testing::add_rectangle(measured, {0, 0, 0.75}, {1.2, 0, 0}, {0, 0.8, 0}, {0, 0, 1}, 0.004, 0, rng, 0.001);
  for (auto& p : measured.points) p.x() += float(rng.normal(0, 0.006));
  std::vector<std::size_t> order(measured.size());
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng.below(i + 1)]);
  const PointCloud sampled = voxel_sample(measured.subset(order), 0.03);
  auto length = [&](const PointCloud& c) {
    planes::Params params;
    planes::Report report;
    const auto set = planes::find_planes(c, params, 1, report);
    EXPECT_EQ(set.planes.size(), 1u);
    double lo = 1e9, hi = -1e9;
    const PlaneFrame frame = set.planes.at(0).frame(set.up());
    for (const auto& q : set.planes.at(0).hull) lo = std::min(lo, frame.from_plane(q).x()), hi = std::max(hi, frame.from_plane(q).x());
    return hi - lo;
  };
  PointCloud unweighted = sampled;
  unweighted.counts.clear();
  EXPECT_NEAR(length(sampled), 1.2, 0.01);
  EXPECT_GT(length(unweighted), 1.2 + 0.015);
}

// The one counter top's outline in a scene, along x and y, with faces ending it at
// `edge_face_depth` (0: its top's half-density ends alone).
std::pair<Eigen::Vector2d, Eigen::Vector2d> counter_top_outline(const PointCloud& c, double edge_face_depth) {
  planes::Params params;
  params.edge_face_depth = edge_face_depth;
  planes::Report report;
  const auto set = planes::find_planes(c, params, 1, report);
  const auto tops = set.with_label(planes::Label::CounterTop);
  EXPECT_EQ(tops.size(), 1u);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
  if (tops.empty()) return {lo, hi};
  const auto& top = set.planes[std::size_t(tops.front())];
  const PlaneFrame frame = top.frame(set.up());
  for (const auto& q : top.hull) lo = lo.cwiseMin(frame.from_plane(q).head<2>()), hi = hi.cwiseMax(frame.from_plane(q).head<2>());
  return {lo, hi};
}

// A counter's top is seen at a grazing angle towards its front, where the robot stands, and its
// density falls off before the edge; its front face below the edge is seen nearly head on. The
// top ends at that face; its back, against no face, where its density halves.
TEST(Planes, ACounterTopEndsAtItsFrontFaceWhereItsTopThinsOut) {
  PointCloud c;
  Rng rng(7);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  testing::add_rectangle(c, {-0.5, -0.5, 0}, 2.5 * X, 3 * Y, Z, 0.03, 0, rng, 0.002);      // the floor
  const std::size_t top_from = c.size();
  testing::add_rectangle(c, {0, 0, 0.85}, 0.58 * X, 2 * Y, Z, 0.007, 0, rng, 0.002);        // the top, densely seen
  testing::add_rectangle(c, {0.58, 0, 0.85}, 0.02 * X, 2 * Y, Z, 0.02, 0, rng, 0.002);      // its last 2 cm, thinly
  for (std::size_t i = top_from; i < c.size(); ++i) c.points[i].x() += float(rng.normal(0, 0.002));  // range noise along the beams
  testing::add_rectangle(c, {0.6, 0, 0.1}, 0.75 * Z, 2 * Y, X, 0.01, 0, rng, 0.003);        // the front, up to the edge
  const auto [top_back, top_front] = counter_top_outline(c, 0.0);
  EXPECT_LT(top_front.x(), 0.59);  // the top's own density halves before the edge
  const auto [back, front] = counter_top_outline(c, 0.03);
  EXPECT_NEAR(front.x(), 0.6, 0.005);
  EXPECT_NEAR(back.x(), top_back.x(), 1e-9);
  EXPECT_NEAR(back.x(), 0.0, 0.01);
}

// In the corner where a counter meets its wall the top's normals tilt towards the wall, so its
// inliers stop a few centimetres short: the top ends at the wall it reaches. Beside a wall 5 cm
// off its free end only range noise spreads past the end, and the end stays.
TEST(Planes, ACounterTopReachesTheWallBehindItNotOneBesideItsFreeEnd) {
  PointCloud c;
  Rng rng(11);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  testing::add_rectangle(c, {-0.5, -0.5, 0}, 3.5 * X, 2 * Y, Z, 0.03, 0, rng, 0.002);  // the floor
  testing::add_rectangle(c, {-0.5, 0, 0}, 3.5 * X, 2.6 * Z, Y, 0.02, 0, rng, 0.002);   // the wall behind, y = 0
  testing::add_rectangle(c, {0, 0, 0}, 1.4 * Y, 2.6 * Z, X, 0.02, 0, rng, 0.002);      // the wall beside, x = 0
  const std::size_t top_from = c.size();
  testing::add_rectangle(c, {0.05, 0, 0.85}, 2 * X, 0.6 * Y, Z, 0.007, 0, rng, 0.002);  // the top, from 5 cm off the side wall
  for (std::size_t i = top_from; i < c.size(); ++i) {
    c.points[i].x() += float(rng.normal(0, 0.005));  // range noise along the beams
    if (c.points[i].y() < 0.03) c.normals[i] = Eigen::Vector3f(0, 0.5f, 0.866f);  // tilted in the corner
  }
  testing::add_rectangle(c, {0.05, 0.6, 0.1}, 2 * X, 0.75 * Z, Y, 0.01, 0, rng, 0.002);  // the front, up to the edge
  const auto [top_lo, top_hi] = counter_top_outline(c, 0.0);
  EXPECT_GT(top_lo.y(), 0.025);  // the tilted corner's points are no inliers
  const auto [lo, hi] = counter_top_outline(c, 0.03);
  EXPECT_NEAR(lo.y(), 0.0, 0.005);
  EXPECT_NEAR(hi.y(), 0.6, 0.005);
  EXPECT_NEAR(lo.x(), 0.05, 0.01);
  EXPECT_NEAR(lo.x(), top_lo.x(), 1e-9);
}

// Beside a tall block (a refrigerator 1 cm off the counter's end) the top's last centimetres
// are seen at grazing angles past the block's corner: on seeds 0, 5 and 7 of the generated
// kitchens the strip between the top's end and the block's side held 0.49, 0.33 and 0.46 of the
// laser points of the strip as deep inside the end, against 0.02 to 0.17 past the free ends 5 cm
// off a wall. At 0.4 the top reaches the block's side; at 0.15 it is a free end.
TEST(Planes, ACounterTopReachesATallBlocksSideWhereItsLastCentimetresThinOut) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  planes::Plane side;  // the block's side at x = 2.06, facing back along -x, 1.8 m tall
  side.coefficients = Eigen::Vector4d(-1, 0, 0, 2.06);
  side.axis = 0;
  const PlaneFrame frame = side.frame(Z);
  std::vector<Eigen::Vector2d> corners;
  for (double y : {0.0, 0.6})
    for (double z : {0.0, 1.8}) corners.push_back(frame.to_plane(Eigen::Vector3d(2.06, y, z)));
  side.hull = convex_hull(corners);
  planes::SurfaceEnd at;
  at.up = Z, at.direction = X, at.other = Y, at.height = 0.85, at.end = 2.035, at.outward = 1, at.across = {0.0, 0.6};
  auto reached = [&](double share) {
    PointCloud top;  // 20 000 points per square metre up to the end, `share` of that beyond it
    Rng rng(12);
    for (int k = 0; k < 1920; ++k) {
      const double x = rng.uniform(1.9, 2.06), y = rng.uniform(0, 0.6);
      if (x < at.end || rng.uniform(0, 1) < share) top.points.emplace_back(float(x), float(y), 0.85f);
    }
    return planes::wall_face_end(top, at, {side}, 0.005);
  };
  EXPECT_NEAR(reached(0.4), 2.06, 0.001);
  EXPECT_TRUE(std::isnan(reached(0.15)));
}

}  // namespace
}  // namespace semap
