// The fronts picture: every front plane that has fixtures, seen straight on, 1 cm per pixel.
#include <algorithm>
#include <cmath>

#include "fronts.hpp"

namespace semap::fronts {
namespace {

constexpr double kPixel = 0.01;  // m
constexpr int kMargin = 10;      // px around and between panels

}  // namespace

Image fronts_picture(const PointCloud& cloud, const planes::PlaneSet& planes, const fixtures::FixtureSet& fixtures,
                     const std::vector<Hypothesis>& hypotheses) {
  const Eigen::Vector3d up = planes.up();
  std::vector<int> shown;
  for (const auto& h : hypotheses)
    if (std::find(shown.begin(), shown.end(), h.plane) == shown.end()) shown.push_back(h.plane);
  std::sort(shown.begin(), shown.end());
  struct Panel {
    int plane;
    Eigen::Vector2d low, high;
    int top;
  };
  std::vector<Panel> panels;
  int width = 2 * kMargin, height = kMargin;
  for (int f : shown) {
    const auto& plane = planes.planes[std::size_t(f)];
    Panel p{f, Eigen::Vector2d::Constant(1e9), Eigen::Vector2d::Constant(-1e9), height};
    for (const auto& q : plane.hull) p.low = p.low.cwiseMin(q), p.high = p.high.cwiseMax(q);
    const Eigen::Vector2i size = ((p.high - p.low) / kPixel).array().ceil().cast<int>();
    width = std::max(width, size.x() + 2 * kMargin);
    height += size.y() + kMargin;
    panels.push_back(p);
  }
  Image image = blank_image(std::max(width, 1), std::max(height, 1));
  for (const auto& panel : panels) {
    const auto& plane = planes.planes[std::size_t(panel.plane)];
    const PlaneFrame frame = plane.frame(up);
    // Image rows grow downwards, the plane's v upwards.
    auto pixel = [&](const Eigen::Vector2d& q) {
      return Eigen::Vector2d(kMargin + (q.x() - panel.low.x()) / kPixel, panel.top + (panel.high.y() - q.y()) / kPixel);
    };
    for (auto i : plane.inliers) {
      const Eigen::Vector2d px = pixel(frame.to_plane(cloud.points[i].cast<double>()));
      draw_dot(image, px.x(), px.y(), 3, cloud.has_rgb() ? cloud.rgb[i] : 0x909090u);
    }
    for (const auto& h : hypotheses) {
      if (h.plane != panel.plane) continue;
      const std::uint32_t colour = h.ambiguous ? 0xFF9900u : 0x00C000u;
      std::array<Eigen::Vector2d, 4> c;
      for (int k = 0; k < 4; ++k) c[std::size_t(k)] = pixel(frame.to_plane(h.corners[std::size_t(k)]));
      for (int k = 0; k < 4; ++k) draw_line(image, c[std::size_t(k)].x(), c[std::size_t(k)].y(), c[std::size_t((k + 1) % 4)].x(), c[std::size_t((k + 1) % 4)].y(), colour, 3);
    }
    for (const auto& h : fixtures.handles) {
      if (h.front != panel.plane) continue;
      const Eigen::Vector2d a = pixel(frame.to_plane(h.a)), b = pixel(frame.to_plane(h.b));
      draw_line(image, a.x(), a.y(), b.x(), b.y(), 0xE00000u, 5);
    }
    for (const auto& k : fixtures.knobs) {
      if (k.front != panel.plane) continue;
      const Eigen::Vector2d centre = pixel(frame.to_plane(k.centre));
      draw_circle(image, centre.x(), centre.y(), std::max(k.radius, 0.02) / kPixel, 0x0040FFu, 3);
    }
  }
  return image;
}

}  // namespace semap::fronts
