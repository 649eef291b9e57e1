// Planes along the room's axes (Blodow et al. V-A) on synthetic surfaces: outlines, ends, and
// what is no surface.
#include "planes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "outline_ends.hpp"
#include "semap/common/geometry.hpp"
#include "synthetic_room.hpp"

namespace semap {
namespace {

using planes::Label;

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
  for (const auto& q : set.planes[0].hull)
    lo = std::min(lo, frame.from_plane(q).x()), hi = std::max(hi, frame.from_plane(q).x());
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
  const double axes_off = std::acos(std::min(1.0, std::abs(set.axes.col(0).dot(X)) > std::abs(set.axes.col(0).dot(Y))
                                                      ? std::abs(set.axes.col(0).dot(X))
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
    for (const auto& q : set.planes.at(0).hull)
      lo = std::min(lo, frame.from_plane(q).x()), hi = std::max(hi, frame.from_plane(q).x());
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
  for (const auto& q : top.hull)
    lo = lo.cwiseMin(frame.from_plane(q).head<2>()), hi = hi.cwiseMax(frame.from_plane(q).head<2>());
  return {lo, hi};
}

// A counter's top is seen at a grazing angle towards its front, where the robot stands, and its
// density falls off before the edge; its front face below the edge is seen nearly head on. The
// top ends at that face; its back, against no face, where its density halves.
TEST(Planes, ACounterTopEndsAtItsFrontFaceWhereItsTopThinsOut) {
  PointCloud c;
  Rng rng(7);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  testing::add_rectangle(c, {-0.5, -0.5, 0}, 2.5 * X, 3 * Y, Z, 0.03, 0, rng, 0.002);  // the floor
  const std::size_t top_from = c.size();
  testing::add_rectangle(c, {0, 0, 0.85}, 0.58 * X, 2 * Y, Z, 0.007, 0, rng, 0.002);    // the top, densely seen
  testing::add_rectangle(c, {0.58, 0, 0.85}, 0.02 * X, 2 * Y, Z, 0.02, 0, rng, 0.002);  // its last 2 cm, thinly
  for (std::size_t i = top_from; i < c.size(); ++i)
    c.points[i].x() += float(rng.normal(0, 0.002));                                   // range noise along the beams
  testing::add_rectangle(c, {0.6, 0, 0.1}, 0.75 * Z, 2 * Y, X, 0.01, 0, rng, 0.003);  // the front, up to the edge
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
  testing::add_rectangle(c, {0.05, 0, 0.85}, 2 * X, 0.6 * Y, Z, 0.007, 0, rng,
                         0.002);  // the top, from 5 cm off the side wall
  for (std::size_t i = top_from; i < c.size(); ++i) {
    c.points[i].x() += float(rng.normal(0, 0.005));                               // range noise along the beams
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

// Range noise at grazing incidence (a front seen along its length) puts a sparse layer of
// points a few cm off the surface, which the slabs find as a plane once the surface's is taken
// (seed 8's fronts under the UTM-30LX preset: 170 points per m2 3 cm in front, against 1500,
// and a twentieth of the measured points per m2). It is no plane; a panel 5 cm proud of the
// same surface, as densely seen, is one.
TEST(Planes, ASparseLayerOfGrazingRangeNoiseBesideASurfaceIsNoPlaneADenseOneIs) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  PointCloud c;
  Rng rng(13);
  testing::add_rectangle(c, {0, 0, 0}, 3 * X, 1 * Z, Y, 0.02, 0, rng, 0.003);  // the surface, y = 0
  c.counts.assign(c.size(), 10);
  for (int k = 0; k < 800; ++k) {  // its scatter, each point a single beam's
    c.points.emplace_back(float(rng.uniform(0, 3)), float(0.035 + rng.normal(0, 0.008)), float(rng.uniform(0, 1)));
    c.normals.emplace_back(0, 1, 0), c.rgb.push_back(0), c.counts.push_back(1);
  }
  auto vertical_planes = [&](const PointCloud& cloud, double reach) {
    planes::Params params;
    params.scatter_reach = reach;
    planes::Report report;
    std::vector<double> offsets;
    for (const auto& p : planes::find_planes(cloud, params, 1, report).planes)
      if (std::abs(p.coefficients.head<3>().dot(Y)) > 0.9) offsets.push_back(std::abs(p.coefficients[3]));
    std::sort(offsets.begin(), offsets.end());
    return offsets;
  };
  ASSERT_EQ(vertical_planes(c, 0.0).size(), 2u);  // without the rule the scatter is a plane
  const auto kept = vertical_planes(c, planes::Params{}.scatter_reach);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_NEAR(kept[0], 0.0, 0.005);
  PointCloud proud = c;  // a dense panel 5 cm proud over a third of it
  testing::add_rectangle(proud, {1, 0.05, 0}, 1 * X, 1 * Z, Y, 0.02, 0, rng, 0.003);
  proud.counts.resize(proud.size(), 10);
  const auto both = vertical_planes(proud, planes::Params{}.scatter_reach);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_NEAR(both[1], 0.05, 0.005);
}

}  // namespace
}  // namespace semap
