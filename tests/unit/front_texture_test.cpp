// The camera's texture of a front plane and the rectangle walked out in it from a fixture
// (stages/camera_texture/camera_texture.hpp, stages/fronts/texture_walk.hpp), on a drawn image of a plane straight
// ahead; and find_fronts with a texture of the synthetic room's same-coloured fronts.
#include <gtest/gtest.h>

#include "camera_texture.hpp"
#include "fixtures.hpp"
#include "fronts.hpp"
#include "planes.hpp"
#include "synthetic_room.hpp"
#include "texture_walk.hpp"

namespace semap::fronts {
namespace {

using texture::add_view;
using texture::blank_texture;
using texture::CameraView;
using texture::TextureParams;

// A camera 1.5 m in front of the plane y = 0 at height 0.5 m, looking at it (-y); its image
// uniform grey with dark lines where the world has x = +-0.3 and z = 0.2 and 0.8.
CameraView camera_facing_the_plane(bool with_lines) {
  CameraView view;
  Eigen::Matrix3d rotation;
  rotation.col(0) = Eigen::Vector3d(-1, 0, 0);  // x right
  rotation.col(1) = Eigen::Vector3d(0, 0, -1);  // y down
  rotation.col(2) = Eigen::Vector3d(0, -1, 0);  // z forward
  view.map_from_camera.linear() = rotation;
  view.map_from_camera.translation() = Eigen::Vector3d(0, 1.5, 0.5);
  view.fx = view.fy = 525, view.cx = 319.5, view.cy = 239.5;
  view.image = blank_image(640, 480, 0x787878);
  if (with_lines) {
    // x = 0.3 is column 319.5 - 525 * 0.3 / 1.5 = 214.5; z = 0.2 is row 239.5 + 525 * 0.3 / 1.5 = 344.5.
    for (const double column : {214.5, 424.5}) draw_line(view.image, column, 0, column, 479, 0x3C3C3C, 2);
    for (const double row : {344.5, 134.5}) draw_line(view.image, 0, row, 639, row, 0x3C3C3C, 2);
  }
  return view;
}

struct TexturedPlane {
  PlaneFrame frame;
  PlaneTexture texture;
  Eigen::Vector2d handle_a, handle_b;
};

TexturedPlane textured_plane(bool with_lines) {
  TexturedPlane s;
  s.frame = PlaneFrame(Eigen::Vector4d(0, 1, 0, 0), Eigen::Vector3d::UnitZ());
  const Eigen::Vector2d a = s.frame.to_plane({-0.5, 0, 0}), b = s.frame.to_plane({0.5, 0, 1.0});
  s.texture = blank_texture(s.frame, a.cwiseMin(b), a.cwiseMax(b), 0.005);
  std::vector<PlaneTexture> textures{s.texture};
  add_view(textures, camera_facing_the_plane(with_lines), {}, TextureParams{});
  s.texture = textures.front();
  s.handle_a = s.frame.to_plane({-0.08, 0, 0.65});
  s.handle_b = s.frame.to_plane({0.08, 0, 0.65});
  return s;
}

TEST(FrontTexture, TheFrontEndsAtTheGapLinesAroundItsHandle) {
  const TexturedPlane s = textured_plane(true);
  ASSERT_GT(s.texture.seen_cells(), s.texture.weight.size() * 9 / 10);
  TextureRectangle rectangle;
  ASSERT_TRUE(front_rectangle(s.texture, s.handle_a, s.handle_b, 0.01, WalkParams{}, rectangle));
  EXPECT_TRUE(rectangle.found[0] && rectangle.found[1] && rectangle.found[2] && rectangle.found[3]);
  const Eigen::Vector2d a = s.frame.to_plane({-0.3, 0, 0.2}), b = s.frame.to_plane({0.3, 0, 0.8});
  const Eigen::Vector2d low = a.cwiseMin(b), high = a.cwiseMax(b);
  for (int axis = 0; axis < 2; ++axis) {
    EXPECT_NEAR(rectangle.low[axis], low[axis], 0.01) << "axis " << axis;
    EXPECT_NEAR(rectangle.high[axis], high[axis], 0.01) << "axis " << axis;
  }
}

TEST(FrontTexture, WithoutAnEdgeNoSideIsFound) {
  const TexturedPlane s = textured_plane(false);
  TextureRectangle rectangle;
  ASSERT_TRUE(front_rectangle(s.texture, s.handle_a, s.handle_b, 0.01, WalkParams{}, rectangle));
  EXPECT_FALSE(rectangle.found[0] || rectangle.found[1] || rectangle.found[2] || rectangle.found[3]);
}

TEST(FrontTexture, AMapPointBeforeThePlaneHidesTheCellsBehindIt) {
  TexturedPlane s = textured_plane(false);
  std::vector<PlaneTexture> textures{
      blank_texture(s.frame, s.texture.low, s.texture.low + Eigen::Vector2d(1, 1), 0.005)};
  // A point 10 cm before the plane's centre, between it and the camera.
  add_view(textures, camera_facing_the_plane(false), {Eigen::Vector3f(0, 0.1f, 0.5f)}, TextureParams{});
  const Eigen::Vector2d centre = (s.frame.to_plane({0, 0, 0.5}) - textures[0].low) / textures[0].cell;
  EXPECT_FALSE(textures[0].seen(int(centre.x()), int(centre.y())));
  EXPECT_TRUE(textures[0].seen(int(centre.x()) + 40, int(centre.y())));
}

TEST(FrontTexture, TooFarAPlaneTakesNothingFromTheImage) {
  TexturedPlane s = textured_plane(false);
  std::vector<PlaneTexture> textures{
      blank_texture(s.frame, s.texture.low, s.texture.low + Eigen::Vector2d(1, 1), 0.005)};
  TextureParams params;
  params.max_range = 1.0;  // the camera stands 1.5 m off
  add_view(textures, camera_facing_the_plane(true), {}, params);
  EXPECT_EQ(textures[0].seen_cells(), 0u);
}

// A drawer 0.6 x 0.3 m whose gap lines stand 5 grey levels over a front at 0.8, with a blurred line 6
// levels strong along the whole ring above its bar and the bar's outline (2) below it: the front's
// own strength is its quietest side's, so the gap lines (under three times the whole ring's median)
// still end it.
TEST(FrontTexture, ALineAlongOneSideOfTheBarDoesNotRaiseTheThreshold) {
  const PlaneFrame frame(Eigen::Vector4d(0, 1, 0, 0), Eigen::Vector3d::UnitZ());
  PlaneTexture t = blank_texture(frame, Eigen::Vector2d(-0.5, 0.0), Eigen::Vector2d(0.5, 0.5), 0.005);
  const Eigen::Vector2d bar_a(-0.2, 0.25), bar_b(0.2, 0.25);
  for (int iv = 0; iv < t.nv; ++iv)
    for (int iu = 0; iu < t.nu; ++iu) {
      const Eigen::Vector2d q = t.low + t.cell * Eigen::Vector2d(iu + 0.5, iv + 0.5);
      double edge = 0.8;
      if (std::abs(q.x()) < 0.25 && q.y() > 0.28 && q.y() < 0.31) edge = 6;  // the line above the bar
      if (std::abs(q.x()) < 0.25 && q.y() > 0.19 && q.y() < 0.22) edge = 2;  // the bar's outline below
      if (std::abs(std::abs(q.x()) - 0.3) < 0.003 || std::abs(q.y() - 0.1) < 0.003 || std::abs(q.y() - 0.4) < 0.003)
        edge = 5;  // the gap lines
      const std::size_t i = std::size_t(iv) * t.nu + iu;
      t.weight[i] = 1, t.edge_sum[i] = edge;
    }
  TextureRectangle rectangle;
  ASSERT_TRUE(front_rectangle(t, bar_a, bar_b, 0.01, WalkParams{}, rectangle));
  EXPECT_TRUE(rectangle.found[0] && rectangle.found[1] && rectangle.found[2] && rectangle.found[3]);
  EXPECT_NEAR(rectangle.low.x(), -0.3, 0.01);
  EXPECT_NEAR(rectangle.high.x(), 0.3, 0.01);
  EXPECT_NEAR(rectangle.low.y(), 0.1, 0.01);
}

// The fixtures' bodies hide what stands behind them: a bar every 5 mm along its line, a knob
// over its face.
TEST(FrontTexture, TheFixturesBodiesCoverTheirBarsAndKnobs) {
  planes::PlaneSet set;
  set.planes.resize(1);
  set.planes[0].coefficients = Eigen::Vector4d(0, 1, 0, 0);
  fixtures::FixtureSet found;
  fixtures::Handle bar;
  bar.a = Eigen::Vector3d(-0.1, 0.03, 0.5), bar.b = Eigen::Vector3d(0.1, 0.03, 0.5), bar.front = 0;
  found.handles.push_back(bar);
  fixtures::Knob knob;
  knob.centre = Eigen::Vector3d(0.4, 0.02, 0.3), knob.radius = 0.02, knob.front = 0;
  found.knobs.push_back(knob);
  const auto bodies = fixture_bodies(found, set);
  auto nearest = [&](const Eigen::Vector3d& p) {
    double best = 1e9;
    for (const auto& b : bodies) best = std::min(best, (b.cast<double>() - p).norm());
    return best;
  };
  for (double x = -0.1; x <= 0.1; x += 0.01) EXPECT_LE(nearest({x, 0.03, 0.5}), 0.003) << x;
  EXPECT_LE(nearest({0.4 + 0.015, 0.02, 0.3}), 0.004);
  EXPECT_LE(nearest({0.4, 0.02, 0.3 - 0.015}), 0.004);
  for (const auto& b : bodies) EXPECT_FALSE(b.x() > -0.11 && b.x() < 0.11 && std::abs(b.z() - 0.5) > 0.001);
}

// The one-colour room's front plane as the camera's texture would show it: grey everywhere, edge
// strength 20 over the gap lines at room x = 0.5, 1.5, 2.5 and z = 0.1, 0.86, and no view of the
// cells of x in `unseen_x` (0.1 m below the line at 1.5 m, or none).
FrontTextures one_colour_room_texture(const testing::SyntheticRoom& room, const planes::PlaneSet& set, int front,
                                      double unseen_from_x, double unseen_to_x) {
  FrontTextures out;
  out.planes.of_plane.assign(set.planes.size(), -1);
  out.planes.of_plane[std::size_t(front)] = 0;
  const PlaneFrame frame = set.planes[std::size_t(front)].frame(set.up());
  const Eigen::Isometry3d room_from_world = room.world_from_room.inverse();
  const double y = testing::SyntheticRoom::kFrontY;
  const Eigen::Vector2d a = frame.to_plane(room.world_from_room * Eigen::Vector3d(0.4, y, 0.0));
  const Eigen::Vector2d b = frame.to_plane(room.world_from_room * Eigen::Vector3d(2.6, y, 0.96));
  PlaneTexture t = blank_texture(frame, a.cwiseMin(b), a.cwiseMax(b), 0.005);
  for (int iv = 0; iv < t.nv; ++iv)
    for (int iu = 0; iu < t.nu; ++iu) {
      const Eigen::Vector3d p =
          room_from_world * frame.from_plane(t.low + t.cell * Eigen::Vector2d(iu + 0.5, iv + 0.5));
      if (p.x() >= unseen_from_x && p.x() < unseen_to_x) continue;
      const std::size_t i = std::size_t(iv) * t.nu + iu;
      bool line = false;
      for (const double x : {0.5, 1.5, 2.5}) line |= std::abs(p.x() - x) < 0.005;
      for (const double z : {testing::SyntheticRoom::kFrontLow, testing::SyntheticRoom::kFrontHigh})
        line |= std::abs(p.z() - z) < 0.005;
      t.weight[i] = 1, t.edge_sum[i] = line ? 20 : 0;
    }
  out.planes.textures.push_back(std::move(t));
  return out;
}

// The one-colour room's fronts with its texture (one_colour_room_texture).
std::vector<Hypothesis> one_colour_room_fronts(double unseen_from_x, double unseen_to_x) {
  const auto room = testing::one_colour_room();
  planes::Report pr;
  const auto set = planes::find_planes(room.cloud, planes::Params{}, 1, pr);
  fixtures::Report fr;
  const auto found = fixtures::find_fixtures(room.cloud, set, fixtures::Params{}, 1, fr);
  if (found.handles.empty()) return {};
  const auto textures = one_colour_room_texture(room, set, found.handles[0].front, unseen_from_x, unseen_to_x);
  Report report;
  return find_fronts(room.cloud, set, found, Params{}, report, &textures);
}

// Same-coloured fronts are one colour region; the gap lines in the camera's texture part them.
TEST(Fronts, GapLinesInTheTextureSeparateSameColouredFronts) {
  const auto hypotheses = one_colour_room_fronts(0, 0);
  ASSERT_EQ(hypotheses.size(), 2u);  // the right front's handle and knob: one front with two fixtures
  for (const auto& h : hypotheses) {
    EXPECT_NEAR(h.width(), 1.0, 0.015);
    EXPECT_NEAR(h.height(), testing::SyntheticRoom::kFrontHigh - testing::SyntheticRoom::kFrontLow, 0.015);
    EXPECT_EQ(h.sides_from_texture(), 4);
    EXPECT_FALSE(h.ambiguous) << h.why;
  }
}

// Where the images did not see the left front's right side, it stops at the right front's left
// side, which they did see, not at the colour region's far end.
TEST(Fronts, ASideTheTextureDidNotEndStopsAtItsNeighboursSide) {
  const auto hypotheses = one_colour_room_fronts(1.3, 1.497);
  ASSERT_EQ(hypotheses.size(), 2u);
  int three_sided = 0;
  for (const auto& h : hypotheses) {
    EXPECT_NEAR(h.width(), 1.0, 0.015);
    three_sided += h.sides_from_texture() == 3;
  }
  EXPECT_EQ(three_sided, 1);
}

}  // namespace
}  // namespace semap::fronts
