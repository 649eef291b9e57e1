// Knobs and bars from the camera (stages/fixtures/texture_knobs.hpp, texture_bars.hpp): drawn textures of a
// steel panel with a black knob, a bar, a gap line; and the knob a rendered image shows.
#include <gtest/gtest.h>

#include "camera_texture.hpp"
#include "texture_bars.hpp"
#include "texture_knobs.hpp"

namespace semap::fixtures {
namespace {

constexpr double kPanel = 190, kBlack = 25;

// The plane y = 0 facing +y, 1 m x 0.5 m from (u, v) = (-0.5, 0); every cell seen, steel grey but
// where `paint` says otherwise.
struct DrawnFront {
  PlaneFrame frame{Eigen::Vector4d(0, 1, 0, 0), Eigen::Vector3d::UnitZ()};
  planes::Plane plane;
  texture::PlaneTexture texture;
  template <class Paint>
  explicit DrawnFront(Paint paint) {
    plane.coefficients = Eigen::Vector4d(0, 1, 0, 0);
    const Eigen::Vector2d low(-0.5, 0), high(0.5, 0.5);
    plane.hull = {low, {high.x(), low.y()}, high, {low.x(), high.y()}};
    if (polygon_area(plane.hull) < 0) std::reverse(plane.hull.begin(), plane.hull.end());
    texture = texture::blank_texture(frame, low, high, 0.005);
    for (int iv = 0; iv < texture.nv; ++iv)
      for (int iu = 0; iu < texture.nu; ++iu) {
        const std::size_t i = std::size_t(iv) * texture.nu + iu;
        texture.weight[i] = 1;
        texture.grey_sum[i] = paint(texture.low + texture.cell * Eigen::Vector2d(iu + 0.5, iv + 0.5));
      }
  }
  std::vector<Knob> knobs(const std::vector<Handle>& handles = {}) const {
    TextureKnobReport report;
    return texture_knobs(texture, 0, plane, frame, PointCloud{}, handles, {}, TextureKnobParams{}, report);
  }
};

const Eigen::Vector2d kKnobAt(0.1, 0.25);

double knob_and(const Eigen::Vector2d& q, double other) { return (q - kKnobAt).norm() <= 0.02 ? kBlack : other; }

TEST(TextureKnobs, ABlackDiscOnASteelPanelIsAKnobAtItsCentre) {
  const DrawnFront front([](const Eigen::Vector2d& q) { return knob_and(q, kPanel); });
  const auto knobs = front.knobs();
  ASSERT_EQ(knobs.size(), 1u);
  EXPECT_LT((front.frame.to_plane(knobs[0].centre) - kKnobAt).norm(), 0.005);
  EXPECT_NEAR(knobs[0].radius, 0.02, 0.006);
}

TEST(TextureKnobs, ASteelKnobOnABlackPanelIsAKnobToo) {
  const DrawnFront front([](const Eigen::Vector2d& q) { return (q - kKnobAt).norm() <= 0.02 ? kPanel : kBlack; });
  EXPECT_EQ(front.knobs().size(), 1u);
}

TEST(TextureKnobs, ABarAGapLineAndAnotherFrontAreNoKnobs) {
  const DrawnFront front([](const Eigen::Vector2d& q) {
    if (std::abs(q.y() - 0.4) <= 0.01 && std::abs(q.x() + 0.2) <= 0.1) return kBlack;  // a 20 cm bar
    if (std::abs(q.x() - 0.3) <= 0.002) return 60.0;                                   // a 4 mm gap line
    if (q.x() > 0.4) return 120.0;                                                     // a darker front
    return kPanel;
  });
  EXPECT_TRUE(front.knobs().empty());
}

TEST(TextureKnobs, ADiscOnABarsFootprintIsTheBarsEnd) {
  const DrawnFront front([](const Eigen::Vector2d& q) { return knob_and(q, kPanel); });
  Handle bar;
  bar.a = front.frame.from_plane(kKnobAt + Eigen::Vector2d(0.03, 0)) + 0.04 * front.frame.normal;
  bar.b = front.frame.from_plane(kKnobAt + Eigen::Vector2d(0.25, 0)) + 0.04 * front.frame.normal;
  bar.radius = 0.01;
  EXPECT_TRUE(front.knobs({bar}).empty());
}

TEST(TextureKnobs, ABlotchInASpeckledFrontIsNoKnob) {
  // Speckle from cell to cell (granite, the images' noise) whose spread is as large as the blotch's contrast.
  const DrawnFront front([](const Eigen::Vector2d& q) {
    const long checker = std::lround(std::floor(q.x() / 0.005)) + std::lround(std::floor(q.y() / 0.005));
    const double speckle = checker % 2 ? 150.0 : 230.0;
    return (q - kKnobAt).norm() <= 0.02 ? 110.0 : speckle;
  });
  EXPECT_TRUE(front.knobs().empty());
}

// The knob's face 2.5 cm proud, seen by a camera 1 m off and 30 degrees to the side: in the
// texture taken in the plane of its face, it is where it is.
TEST(TextureKnobs, AKnobInARenderedImageIsFoundInTheTextureOfItsFace) {
  const Eigen::Vector3d knob(0.1, 0.025, 0.25);  // the face's centre, world (y: out of the front)
  texture::CameraView view;
  const Eigen::Vector3d camera = knob + Eigen::Vector3d(0.5, 0.866, 0.0);
  const Eigen::Vector3d forward = (knob - camera).normalized(),
                        right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  view.map_from_camera.linear().col(0) = right;
  view.map_from_camera.linear().col(1) = forward.cross(right);
  view.map_from_camera.linear().col(2) = forward;
  view.map_from_camera.translation() = camera;
  view.fx = view.fy = 525, view.cx = 319.5, view.cy = 239.5;
  view.image = blank_image(640, 480, pack_rgb(190, 190, 190));
  // The face's disc, drawn pixel by pixel where its rays meet the face's plane.
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const Eigen::Vector3d ray =
          view.map_from_camera.linear() * Eigen::Vector3d((x - 319.5) / 525, (y - 239.5) / 525, 1);
      const double t = (knob.y() - camera.y()) / ray.y();
      const Eigen::Vector3d hit = camera + t * ray;
      if ((hit - knob).norm() <= 0.02) {
        const std::size_t px = (std::size_t(y) * 640 + x) * 3;
        view.image.rgb[px] = view.image.rgb[px + 1] = view.image.rgb[px + 2] = 25;
      }
    }
  DrawnFront front([](const Eigen::Vector2d&) { return 0.0; });
  const PlaneFrame face(Eigen::Vector4d(0, 1, 0, -0.025), Eigen::Vector3d::UnitZ());
  std::vector<texture::PlaneTexture> textures{texture::blank_texture(face, {-0.5, 0}, {0.5, 0.5}, 0.005)};
  texture::add_view(textures, view, {}, texture::TextureParams{});
  TextureKnobReport report;
  const auto knobs =
      texture_knobs(textures[0], 0, front.plane, front.frame, PointCloud{}, {}, {}, TextureKnobParams{}, report);
  ASSERT_EQ(knobs.size(), 1u);
  EXPECT_LT((front.frame.to_plane(knobs[0].centre) - front.frame.to_plane(knob)).norm(), 0.005);
}

}  // namespace
}  // namespace semap::fixtures

namespace semap::fixtures {
namespace {

// Bars on the plane y = 0 (facing +y) at z = 0.3, 4 cm in front; the strip painted by `paint` at
// the bar's depth (a 1 cm steel bar: grey 230 on a 120 front where the paint says so).
struct DrawnBars {
  PlaneFrame front{Eigen::Vector4d(0, 1, 0, 0), Eigen::Vector3d::UnitZ()};
  Handle bar(double x0, double x1) const {
    Handle h;
    h.front = 0;
    h.a = Eigen::Vector3d(x0, 0.04, 0.3), h.b = Eigen::Vector3d(x1, 0.04, 0.3);
    h.radius = 0.005;
    return h;
  }
  template <class Paint>
  std::vector<Handle> walked(std::vector<Handle> bars, Paint paint, BarWalkReport& report) const {
    std::vector<texture::PlaneTexture> strips;
    for (const auto& h : bars) {
      auto strip = bar_strip(front, h, {-2, -2}, {2, 2}, BarWalkParams{}, 0.005);
      for (int iv = 0; iv < strip.nv; ++iv)
        for (int iu = 0; iu < strip.nu; ++iu) {
          const std::size_t i = std::size_t(iv) * strip.nu + iu;
          const Eigen::Vector3d p =
              strip.frame.from_plane(strip.low + strip.cell * Eigen::Vector2d(iu + 0.5, iv + 0.5));
          strip.weight[i] = 1;
          strip.grey_sum[i] = std::abs(p.z() - 0.3) <= 0.005 && paint(p.x()) ? 230.0 : 120.0;
        }
      strips.push_back(std::move(strip));
    }
    std::vector<PlaneFrame> fronts(bars.size(), front);
    walk_bars(bars, strips, fronts, PointCloud{}, BarWalkParams{}, report);
    return bars;
  }
};

TEST(TextureBars, PiecesOfABarTheImagesSeeWholeAreWalkedOutToOneBar) {
  const DrawnBars scene;
  BarWalkReport report;
  // The laser saw [-0.4, -0.2] and [0.1, 0.3] of a bar from -0.5 to 0.5.
  const auto bars = scene.walked(
      {scene.bar(-0.4, -0.2), scene.bar(0.1, 0.3)}, [](double x) { return std::abs(x) <= 0.5; }, report);
  ASSERT_EQ(bars.size(), 1u);
  EXPECT_NEAR(std::min(bars[0].a.x(), bars[0].b.x()), -0.5, 0.01);
  EXPECT_NEAR(std::max(bars[0].a.x(), bars[0].b.x()), 0.5, 0.01);
  EXPECT_NEAR(bars[0].a.y(), 0.04, 1e-9);  // at the bar's depth
}

TEST(TextureBars, TwoCollinearBarsTheLaserJoinedAreSplitAtThePanelBetween) {
  const DrawnBars scene;
  BarWalkReport report;
  // Bars [-0.5, -0.05] and [0.05, 0.5]; the laser's piece spans both.
  const auto bars = scene.walked(
      {scene.bar(-0.3, 0.3)}, [](double x) { return std::abs(x) >= 0.05 && std::abs(x) <= 0.5; }, report);
  ASSERT_EQ(bars.size(), 2u);
  EXPECT_EQ(report.split, 1u);
  for (const auto& b : bars) EXPECT_NEAR(std::abs(b.b.x() - b.a.x()), 0.45, 0.015);
}

TEST(TextureBars, ABarTheImagesDoNotShowStaysAsTheLaserFoundIt) {
  const DrawnBars scene;
  BarWalkReport report;
  const auto bars = scene.walked(
      {scene.bar(-0.2, 0.2)}, [](double) { return false; }, report);
  ASSERT_EQ(bars.size(), 1u);
  EXPECT_DOUBLE_EQ(bars[0].a.x(), -0.2);
  EXPECT_DOUBLE_EQ(bars[0].b.x(), 0.2);
  EXPECT_EQ(report.walked, 0u);
}

}  // namespace
}  // namespace semap::fixtures

namespace semap::fixtures {
namespace {

// A front's face texture (DrawnFront's plane) with a bright 30 cm bar at v = 0.3 and a dark gap
// line across the whole front at v = 0.1; the map's points: the front's own noise in the prism
// everywhere (one per 4 cm) and, with `bar_points`, the bar's 4 cm in front along it.
std::vector<Handle> bars_on_a_drawn_front(bool bar_points, BarSearchReport& report) {
  const DrawnFront front([](const Eigen::Vector2d& q) {
    if (std::abs(q.y() - 0.3) <= 0.006 && std::abs(q.x()) <= 0.15) return 240.0;
    if (std::abs(q.y() - 0.1) <= 0.003) return 60.0;
    return 150.0;
  });
  PointCloud cloud;
  for (double u = -0.48; u <= 0.48; u += 0.04)
    for (double v = 0.02; v <= 0.48; v += 0.04)
      cloud.points.push_back(front.frame.from_plane({u, v}).cast<float>() + 0.03f * front.frame.normal.cast<float>());
  if (bar_points)
    for (double u = -0.14; u <= 0.14; u += 0.02)
      cloud.points.push_back((front.frame.from_plane({u, 0.3}) + 0.04 * front.frame.normal).cast<float>());
  return texture_bars(front.texture, 0, front.frame, cloud, {}, {}, BarSearchParams{}, report);
}

TEST(TextureBars, ABarTheLaserMissedIsFoundWhereTheMapsPointsStandBeforeIt) {
  BarSearchReport report;
  const auto bars = bars_on_a_drawn_front(true, report);
  ASSERT_EQ(bars.size(), 1u);  // the bar, not the gap line
  const PlaneFrame frame(Eigen::Vector4d(0, 1, 0, 0), Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(frame.to_plane(bars[0].centre()).y(), 0.3, 0.006);
  EXPECT_NEAR(bars[0].length(), 0.30, 0.02);
  EXPECT_NEAR(frame.distance(bars[0].a), 0.04, 1e-6);
  EXPECT_GE(report.no_laser, 1u);  // the gap line
}

TEST(TextureBars, ABarOfTheImagesAloneIsNoHandle) {
  BarSearchReport report;
  EXPECT_TRUE(bars_on_a_drawn_front(false, report).empty());
}

}  // namespace
}  // namespace semap::fixtures
