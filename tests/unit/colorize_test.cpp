// Colourisation on scenes worked out by hand: the right pixel's colour, occlusion, averaging
// over images, and flags where no image sees a point.
#include <gtest/gtest.h>

#include "colorize.hpp"
#include "semap/common/error.hpp"

namespace semap::colorize {
namespace {

// A camera at the base origin looking along +x (optical frame: z forward, x right, y down).
RawImage camera(int w, int h) {
  RawImage raw;
  raw.width = w;
  raw.height = h;
  raw.fx = raw.fy = 50;
  raw.cx = (w - 1) / 2.0;
  raw.cy = (h - 1) / 2.0;
  Eigen::Matrix3d optical_in_base;
  optical_in_base << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  raw.base_from_camera.linear() = optical_in_base;
  return raw;
}

// Left half (u < w/2) red, right half blue.
Image split_image(int w, int h, std::uint8_t shade = 200) {
  Image image{w, h, std::vector<std::uint8_t>(std::size_t(w) * h * 3, 0)};
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) image.rgb[(std::size_t(v) * w + u) * 3 + (u < w / 2 ? 0 : 2)] = shade;
  return image;
}

TEST(Colorize, PointsTakeThePixelTheyProjectOntoAndHiddenOnesAreFlagged) {
  RawScan scan;
  RawSweep sweep;
  sweep.points = {{2, 0.5, 0}, {2, -0.5, 0}, {3.5, 0.5, 0}, {-1, 0, 0}, {2, 0, 5}};
  // A wall of points at x = 2 so that the depth buffer knows what is in front.
  for (float y = -1; y <= 1; y += 0.02f)
    for (float z = -0.3f; z <= 0.3f; z += 0.02f) sweep.points.emplace_back(2.f, y, z);
  scan.sweeps.push_back(sweep);
  scan.images.push_back(camera(64, 48));
  Report report;
  const PointCloud cloud = colorize(scan, {split_image(64, 48)}, Params{}, report);
  ASSERT_EQ(cloud.size(), sweep.points.size());
  EXPECT_EQ(cloud.rgb[0], pack_rgb(200, 0, 0));  // left of the optical axis: the red half
  EXPECT_EQ(cloud.rgb[1], pack_rgb(0, 0, 200));
  EXPECT_EQ(cloud.flags[0], kFlagColourSeen);  // seen, from sweep 0
  EXPECT_EQ(cloud.flags[2], 0u);  // behind the wall: hidden from the camera
  EXPECT_EQ(cloud.rgb[2], 0u);
  EXPECT_EQ(cloud.flags[3], 0u);  // behind the camera
  EXPECT_EQ(cloud.flags[4], 0u);  // above the field of view
  EXPECT_GE(report.occluded, 1u);
  EXPECT_EQ(report.seen + report.occluded + 2, report.points);
}

TEST(Colorize, OverlappingImagesAreAveragedAndSweepsMergeIntoTheScanFrame) {
  RawScan scan;
  RawSweep first, turned;
  first.points = {{2, 0.5, 0}};
  // The second sweep was taken after turning 90 degrees left: its x axis is the scan's y.
  turned.base_from_sweep.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  turned.points = {{0.5, -2, 0}};  // the same place as first.points[0], in the turned frame
  scan.sweeps = {first, turned};
  scan.images = {camera(64, 48), camera(64, 48)};
  scan.images[1].sweep = 0;
  Report report;
  const PointCloud cloud = colorize(scan, {split_image(64, 48, 200), split_image(64, 48, 100)}, Params{}, report);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_TRUE(cloud.points[1].isApprox(cloud.points[0], 1e-5f));
  EXPECT_EQ(sweep_of(cloud.flags[0]), 0u);
  EXPECT_EQ(sweep_of(cloud.flags[1]), 1u);
  EXPECT_EQ(cloud.rgb[0], pack_rgb(150, 0, 0));  // the mean of both images
  EXPECT_NEAR(report.images_per_seen_point, 2.0, 1e-12);
}

TEST(Colorize, AnImageOfTheWrongSizeOrNoImageIsAnInputError) {
  RawScan scan;
  scan.sweeps.push_back(RawSweep{{{2, 0, 0}}, {}, Eigen::Isometry3d::Identity()});
  scan.images.push_back(camera(64, 48));
  Report report;
  EXPECT_THROW(colorize(scan, {split_image(32, 48)}, Params{}, report), InputError);
  scan.images.clear();
  EXPECT_THROW(colorize(scan, {}, Params{}, report), InputError);  // no images: a clear error, not a black cloud
  Params geometry;
  geometry.geometry_without_images = true;  // unless asked for the geometry alone: no colour field at all
  const PointCloud cloud = colorize(scan, {}, geometry, report);
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_FALSE(cloud.has_rgb());
  EXPECT_EQ(cloud.flags.at(0) & kFlagColourSeen, 0u);
}

}  // namespace
}  // namespace semap::colorize
