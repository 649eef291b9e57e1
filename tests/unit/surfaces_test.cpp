// Horizontal surfaces (Trevor et al.): what iterative RANSAC keeps and what its rules lose, the
// wall bands it must not take for surfaces, merging across scans, and a camera-frame cloud
// whose up direction is estimated.
#include "surfaces.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "semap/common/random.hpp"

namespace semap {
namespace {

// A grid of points on the rectangle [x0, x1] x [y0, y1] at height z, `step` apart, normals up.
void add_level(PointCloud& cloud, double x0, double x1, double y0, double y1, double z, double step, Rng& rng) {
  for (double x = x0; x <= x1 + 1e-9; x += step)
    for (double y = y0; y <= y1 + 1e-9; y += step) {
      cloud.points.emplace_back(float(x), float(y), float(z + rng.normal(0, 0.002)));
      cloud.normals.emplace_back(0.f, 0.f, 1.f);
    }
}

// A wall x = 0 from the floor to 2.5 m; `level_normals`: the normals along its 1.2 m band point up
// (what PCA gives on a sparse scan line: ill-defined, so any direction across the line).
void add_wall(PointCloud& cloud, double y0, double y1, double step, bool level_normals, Rng& rng) {
  for (double y = y0; y <= y1 + 1e-9; y += step)
    for (double z = 0.0; z <= 2.5 + 1e-9; z += step) {
      cloud.points.emplace_back(float(rng.normal(0, 0.002)), float(y), float(z));
      const bool band = std::abs(z - 1.2) < 0.03;
      cloud.normals.emplace_back(band && level_normals ? Eigen::Vector3f::UnitZ() : Eigen::Vector3f::UnitX());
    }
}

PointCloud room(Rng& rng) {
  PointCloud cloud;
  add_level(cloud, 0.0, 4.0, 0.0, 4.0, 0.0, 0.05, rng);       // floor
  add_wall(cloud, 0.0, 4.0, 0.02, true, rng);
  add_level(cloud, 1.5, 2.5, 1.5, 2.1, 0.75, 0.02, rng);      // a table top, 1 x 0.6 m
  add_level(cloud, 0.05, 0.35, 3.0, 3.6, 0.60, 0.03, rng);    // a shelf board, 0.3 x 0.6 m, 231 points
  cloud.sensor_origin = Eigen::Vector3f(2.0f, 3.0f, 1.2f);
  return cloud;
}

TEST(Surfaces, TheTableIsFoundTheWallsBandIsNotAndTheSmallShelfIsLostTo500Points) {
  Rng rng(1);
  const PointCloud cloud = room(rng);
  surfaces::Params p;
  surfaces::ScanReport report;
  const surfaces::Frame frame;
  const auto found = surfaces::scan_surfaces(cloud, frame, p, 7, 0, report);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].height, 0.75, 0.005);
  EXPECT_NEAR(found[0].hull_area, 0.6, 0.03);
  EXPECT_NEAR(found[0].normal.z(), 1.0, 1e-3);
  EXPECT_EQ(report.out_of_band, 1u);  // the floor; the shelf board's plane has fewer than 500 points
  // With a lower bar the board is kept, and the wall's band still is no surface.
  p.min_points = 200;
  surfaces::ScanReport lower;
  const auto more = surfaces::scan_surfaces(cloud, frame, p, 7, 0, lower);
  ASSERT_EQ(more.size(), 2u);
  for (const auto& s : more) EXPECT_TRUE(std::abs(s.height - 0.75) < 0.01 || std::abs(s.height - 0.60) < 0.01) << s.height;
}

TEST(Surfaces, HalvesOfATableSeenFromTwoScansMergeIntoOne) {
  Rng rng(2);
  PointCloud left, right;
  add_level(left, 1.0, 1.55, 1.0, 1.8, 0.74, 0.02, rng);
  add_level(right, 1.52, 2.2, 1.0, 1.8, 0.745, 0.02, rng);
  left.sensor_origin = right.sensor_origin = Eigen::Vector3f(0.5f, 0.5f, 1.2f);
  add_level(left, 3.0, 3.6, 3.0, 3.6, 0.9, 0.02, rng);  // and a counter far from it
  surfaces::Params p;
  const surfaces::Frame frame;
  surfaces::ScanReport a, b;
  auto all = surfaces::scan_surfaces(left, frame, p, 1, 0, a);
  for (auto& s : surfaces::scan_surfaces(right, frame, p, 2, 1, b)) all.push_back(std::move(s));
  ASSERT_EQ(all.size(), 3u);
  const auto merged = surfaces::merge_surfaces(all, frame, p);
  ASSERT_EQ(merged.size(), 2u);
  const auto& table = std::abs(merged[0].height - 0.74) < 0.02 ? merged[0] : merged[1];
  EXPECT_EQ(table.scans, (std::vector<int>{0, 1}));
  EXPECT_NEAR(table.hull_area, 1.2 * 0.8, 0.05);
}

TEST(Surfaces, ACameraFramesUpIsTheLargestPlanesNormalTowardsTheCamera) {
  // A table 1 m below and in front of a camera looking down 40 degrees; camera frame z forward.
  Rng rng(3);
  PointCloud cloud;
  const Eigen::Matrix3f camera_from_world =
      (Eigen::AngleAxisf(float(-M_PI / 2 - 0.7), Eigen::Vector3f::UnitX())).toRotationMatrix();
  for (double x = -0.5; x <= 0.5; x += 0.01)
    for (double y = 0.8; y <= 1.6; y += 0.01)
      cloud.points.push_back(camera_from_world * Eigen::Vector3f(float(x), float(y), float(-1.0 + rng.normal(0, 0.002))));
  surfaces::Params p;
  const Eigen::Vector3d up = surfaces::estimate_up(cloud, p, 1);
  EXPECT_NEAR(up.dot((camera_from_world * Eigen::Vector3f::UnitZ()).cast<double>()), 1.0, 1e-3);
}

// Below 500 points a cluster is no surface of its own (Trevor et al.'s rule), but the end of a
// counter that one scan saw only a little of joins the counter another scan saw whole.
TEST(Surfaces, AFragmentJoinsTheSurfaceItTouchesAndAloneIsDropped) {
  Rng rng(4);
  PointCloud a, b;
  add_level(a, 3.0, 3.6, 0.0, 0.6, 0.9, 0.02, rng);    // a counter, 961 points
  add_level(b, 0.0, 1.0, 0.0, 0.6, 0.9, 0.02, rng);    // another one, 1581 points
  add_level(b, 3.62, 3.8, 0.0, 0.6, 0.9, 0.02, rng);   // the first one's end: 310 points
  add_level(b, 2.0, 2.2, 3.0, 3.6, 0.9, 0.02, rng);    // a board of the same height alone: 341 points
  a.sensor_origin = b.sensor_origin = Eigen::Vector3f(2.0f, 1.5f, 1.2f);
  surfaces::Params p;
  const surfaces::Frame frame;
  surfaces::ScanReport ra, rb;
  auto all = surfaces::scan_surfaces(a, frame, p, 1, 0, ra);
  for (auto& s : surfaces::scan_surfaces(b, frame, p, 2, 1, rb)) all.push_back(std::move(s));
  EXPECT_EQ(rb.fragments, 2u);
  const auto merged = surfaces::merge_surfaces(all, frame, p);
  ASSERT_EQ(merged.size(), 2u);
  const auto& far = merged[0].hull_area > 0.5 ? merged[1] : merged[0];
  EXPECT_EQ(far.scans, (std::vector<int>{0, 1}));
  EXPECT_NEAR(far.hull_area, 0.8 * 0.6, 0.03);
  // Without fragments the counter keeps only what scan 0 saw.
  p.join_fragments = false;
  surfaces::ScanReport qa, qb;
  auto plain = surfaces::scan_surfaces(a, frame, p, 1, 0, qa);
  for (auto& s : surfaces::scan_surfaces(b, frame, p, 2, 1, qb)) plain.push_back(std::move(s));
  const auto without = surfaces::merge_surfaces(plain, frame, p);
  ASSERT_EQ(without.size(), 2u);
  for (const auto& s : without) EXPECT_EQ(s.scans.size(), 1u);
}

// A box's top 4 cm over the table it stands on, beside it in one scan: two surfaces (one scan's
// surfaces differ by noise only). The same heights from two scans are one surface: registration
// may put one scan's table 4 cm off the other's.
TEST(Surfaces, OneScansBoxTopIsNotItsTableTwoScansSurfacesAtThatHeightAreOne) {
  Rng rng(5);
  const surfaces::Frame frame;
  const surfaces::Params p;
  auto surface = [&](double x0, double x1, double z, int scan) {
    PointCloud cloud;
    add_level(cloud, x0, x1, 0.0, 0.5, z, 0.02, rng);
    surfaces::Surface s;
    s.points = cloud.points;
    s.height = z;
    s.scans = {scan};
    surfaces::outline(s, frame);
    return s;
  };
  EXPECT_EQ(surfaces::merge_surfaces({surface(0.0, 1.0, 0.75, 0), surface(1.02, 1.3, 0.79, 0)}, frame, p).size(), 2u);
  EXPECT_EQ(surfaces::merge_surfaces({surface(0.0, 1.0, 0.75, 0), surface(1.02, 1.3, 0.79, 1)}, frame, p).size(), 1u);
}

// A camera's organized cloud of a 1 x 0.7 m table at 0.75 m, seen from 0.75 m over its near
// edge, with a 15 cm band of its columns (wider than the 10 cm clustering) not table: `band`
// says what the camera sees there instead.
enum class Band { Shadow, ObjectInFront, FloorBehind };
PointCloud table_with_band(Band band) {
  PointCloud cloud;
  cloud.width = 100;
  cloud.height = 70;
  cloud.sensor_origin = Eigen::Vector3f(0.f, 0.f, 1.5f);
  Rng rng(3);
  for (std::uint32_t r = 0; r < cloud.height; ++r)
    for (std::uint32_t c = 0; c < cloud.width; ++c) {
      const double x = -0.5 + 0.01 * c, y = 0.3 + 0.01 * r;
      Eigen::Vector3f point(float(x), float(y), float(0.75 + rng.normal(0, 0.002)));
      if (x >= -0.05 && x < 0.10) {
        // On the ray to the table point: nothing, a box 15 cm over it, or the floor 0.75 m below.
        const Eigen::Vector3f ray = point - cloud.sensor_origin;
        if (band == Band::Shadow) point = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
        if (band == Band::ObjectInFront) point = cloud.sensor_origin + ray * float((1.5 - 0.9) / 0.75);
        if (band == Band::FloorBehind) point = cloud.sensor_origin + ray * float(1.5 / 0.75);
      }
      cloud.points.push_back(point);
    }
  return cloud;
}

TEST(Surfaces, PiecesOfATableThatAShadowOrAnObjectSplitsAreOneSurfaceAGapToTheFloorIsNot) {
  surfaces::Params p;
  p.min_elevation_deg = 0;
  const surfaces::Frame frame;
  auto tables = [&](Band band, double shadow_gap) {
    p.shadow_gap = shadow_gap;
    surfaces::ScanReport report;
    int count = 0;
    for (const auto& s : surfaces::scan_surfaces(table_with_band(band), frame, p, 1, 0, report))
      count += std::abs(s.height - 0.75) < 0.01;
    return count;
  };
  EXPECT_EQ(tables(Band::Shadow, 0), 2);  // Trevor et al.'s clustering alone splits it
  EXPECT_EQ(tables(Band::Shadow, 0.5), 1);
  EXPECT_EQ(tables(Band::ObjectInFront, 0.5), 1);
  EXPECT_EQ(tables(Band::FloorBehind, 0.5), 2);
}

}  // namespace
}  // namespace semap
