// The fronts picture: every front plane that has fixtures, seen straight on, 1 cm per pixel.
#include <algorithm>
#include <cmath>

#include "fronts.hpp"

namespace semap::fronts {
namespace {

constexpr double kPixel = 0.01;  // m
constexpr int kMargin = 10;      // px around and between panels

struct Canvas {
  Image image;
  void put(int u, int v, std::uint32_t rgb) {
    if (u < 0 || v < 0 || u >= image.width || v >= image.height) return;
    auto* p = &image.rgb[(std::size_t(v) * image.width + u) * 3];
    p[0] = std::uint8_t(rgb >> 16), p[1] = std::uint8_t(rgb >> 8), p[2] = std::uint8_t(rgb);
  }
  void line(Eigen::Vector2d a, Eigen::Vector2d b, std::uint32_t rgb, int thick = 1) {
    const int steps = int(std::ceil((b - a).norm())) + 1;
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (double(s) / steps);
      for (int du = -thick / 2; du <= thick / 2; ++du)
        for (int dv = -thick / 2; dv <= thick / 2; ++dv) put(int(std::lround(p.x())) + du, int(std::lround(p.y())) + dv, rgb);
    }
  }
};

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
  Canvas canvas;
  canvas.image.width = std::max(width, 1);
  canvas.image.height = std::max(height, 1);
  canvas.image.rgb.assign(std::size_t(canvas.image.width) * canvas.image.height * 3, 255);
  for (const auto& panel : panels) {
    const auto& plane = planes.planes[std::size_t(panel.plane)];
    const PlaneFrame frame = plane.frame(up);
    // Image rows grow downwards, the plane's v upwards.
    auto pixel = [&](const Eigen::Vector2d& q) {
      return Eigen::Vector2d(kMargin + (q.x() - panel.low.x()) / kPixel, panel.top + (panel.high.y() - q.y()) / kPixel);
    };
    for (auto i : plane.inliers) {
      const Eigen::Vector2d px = pixel(frame.to_plane(cloud.points[i].cast<double>()));
      const std::uint32_t rgb = cloud.has_rgb() ? cloud.rgb[i] : 0x909090u;
      for (int du = 0; du < 3; ++du)
        for (int dv = 0; dv < 3; ++dv) canvas.put(int(px.x()) + du - 1, int(px.y()) + dv - 1, rgb);
    }
    for (const auto& h : hypotheses) {
      if (h.plane != panel.plane) continue;
      const std::uint32_t colour = h.ambiguous ? 0xFF9900u : 0x00C000u;
      std::array<Eigen::Vector2d, 4> c;
      for (int k = 0; k < 4; ++k) c[std::size_t(k)] = pixel(frame.to_plane(h.corners[std::size_t(k)]));
      for (int k = 0; k < 4; ++k) canvas.line(c[std::size_t(k)], c[std::size_t((k + 1) % 4)], colour, 3);
    }
    for (const auto& h : fixtures.handles)
      if (h.front == panel.plane) canvas.line(pixel(frame.to_plane(h.a)), pixel(frame.to_plane(h.b)), 0xE00000u, 5);
    for (const auto& k : fixtures.knobs) {
      if (k.front != panel.plane) continue;
      const Eigen::Vector2d centre = frame.to_plane(k.centre);
      for (int s = 0; s < 24; ++s) {
        const double a0 = 2 * M_PI * s / 24, a1 = 2 * M_PI * (s + 1) / 24;
        const double r = std::max(k.radius, 0.02);
        canvas.line(pixel(centre + r * Eigen::Vector2d(std::cos(a0), std::sin(a0))), pixel(centre + r * Eigen::Vector2d(std::cos(a1), std::sin(a1))),
                    0x0040FFu, 3);
      }
    }
  }
  return canvas.image;
}

}  // namespace semap::fronts
