#include "camera_texture.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "semap/common/pointcloud.hpp"

namespace semap::texture {
namespace {

// A texture over a whole wall at 5 mm is 10^6 cells; more is a plane no front is on.
constexpr std::size_t kMaxCells = 4'000'000;
// The depth buffer at half the image's resolution: a map point's splat is 4 to 10 pixels wide.
constexpr int kBufferScale = 2;

struct DepthBuffer {
  int width = 0, height = 0;
  std::vector<float> depth;
  float at(double u, double v) const {
    const int x = std::clamp(int(u) / kBufferScale, 0, width - 1), y = std::clamp(int(v) / kBufferScale, 0, height - 1);
    return depth[std::size_t(y) * width + x];
  }
};

DepthBuffer occluder_depths(const CameraView& view, const std::vector<Eigen::Vector3f>& occluders,
                            const TextureParams& p) {
  DepthBuffer buffer;
  buffer.width = (view.image.width + kBufferScale - 1) / kBufferScale;
  buffer.height = (view.image.height + kBufferScale - 1) / kBufferScale;
  buffer.depth.assign(std::size_t(buffer.width) * buffer.height, std::numeric_limits<float>::infinity());
  const Eigen::Isometry3f camera_from_map = view.map_from_camera.inverse().cast<float>();
  for (const auto& point : occluders) {
    const Eigen::Vector3f c = camera_from_map * point;
    if (c.z() < 0.1f || c.z() > p.max_range + 1) continue;
    const double u = view.fx * c.x() / c.z() + view.cx, v = view.fy * c.y() / c.z() + view.cy;
    const int radius = std::min(20, int(std::ceil(0.5 * view.fx * p.occluder_spacing / c.z() / kBufferScale)));
    const int x0 = int(std::floor(u / kBufferScale)), y0 = int(std::floor(v / kBufferScale));
    for (int y = std::max(0, y0 - radius); y <= std::min(buffer.height - 1, y0 + radius); ++y)
      for (int x = std::max(0, x0 - radius); x <= std::min(buffer.width - 1, x0 + radius); ++x) {
        float& d = buffer.depth[std::size_t(y) * buffer.width + x];
        d = std::min(d, c.z());
      }
  }
  return buffer;
}

std::vector<float> grey_image(const Image& image) {
  std::vector<float> grey(std::size_t(image.width) * image.height);
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const std::uint8_t* px = image.at(u, v);
      grey[std::size_t(v) * image.width + u] = float(grey_level(pack_rgb(px[0], px[1], px[2])));
    }
  return grey;
}

// How far each pixel's grey level stands from the mean of the 7 x 7 pixels around it: a gap line
// (1 to 2 pixels) or an edge stands out by most of its contrast, while the shading of a flat
// front, which differs from view to view, cancels.
std::vector<float> edge_image(const std::vector<float>& grey, int w, int h) {
  constexpr int r = 3;
  std::vector<double> integral(std::size_t(w + 1) * (h + 1), 0.0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      integral[std::size_t(v + 1) * (w + 1) + u + 1] =
          grey[std::size_t(v) * w + u] + integral[std::size_t(v) * (w + 1) + u + 1] +
          integral[std::size_t(v + 1) * (w + 1) + u] - integral[std::size_t(v) * (w + 1) + u];
  std::vector<float> edge(grey.size());
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int u0 = std::max(0, u - r), u1 = std::min(w, u + r + 1), v0 = std::max(0, v - r),
                v1 = std::min(h, v + r + 1);
      const double sum = integral[std::size_t(v1) * (w + 1) + u1] - integral[std::size_t(v0) * (w + 1) + u1] -
                         integral[std::size_t(v1) * (w + 1) + u0] + integral[std::size_t(v0) * (w + 1) + u0];
      edge[std::size_t(v) * w + u] =
          float(std::abs(grey[std::size_t(v) * w + u] - sum / double((u1 - u0) * (v1 - v0))));
    }
  return edge;
}

// The cells of `t` the view can see: within max_range of the camera and inside the image's four
// corner rays where they meet the plane (all four must; else the range alone bounds them).
// Empty (lo > hi) when none.
void visible_cells(const PlaneTexture& t, const CameraView& view, double max_range, Eigen::Vector2i& lo,
                   Eigen::Vector2i& hi) {
  const Eigen::Vector3d camera = view.map_from_camera.translation();
  const double d = t.frame.distance(camera);
  lo = Eigen::Vector2i(1, 1), hi = Eigen::Vector2i(0, 0);
  if (d <= 0 || d >= max_range) return;
  const double radius = std::sqrt(max_range * max_range - d * d);
  const Eigen::Vector2d foot = t.frame.to_plane(camera);
  Eigen::Vector2d low = foot.array() - radius, high = foot.array() + radius;
  Eigen::Vector2d seen_low = Eigen::Vector2d::Constant(1e18), seen_high = Eigen::Vector2d::Constant(-1e18);
  bool bounded = true;
  for (const auto& [x, y] : {std::pair{0.0, 0.0},
                             {double(view.image.width), 0.0},
                             {0.0, double(view.image.height)},
                             {double(view.image.width), double(view.image.height)}}) {
    const Eigen::Vector3d ray =
        view.map_from_camera.linear() * Eigen::Vector3d((x - view.cx) / view.fx, (y - view.cy) / view.fy, 1.0);
    const double along = t.frame.normal.dot(ray);
    if (along >= -1e-9) {
      bounded = false;
      break;
    }
    const Eigen::Vector2d hit = t.frame.to_plane(camera + (-d / along) * ray);
    seen_low = seen_low.cwiseMin(hit), seen_high = seen_high.cwiseMax(hit);
  }
  if (bounded) low = low.cwiseMax(seen_low), high = high.cwiseMin(seen_high);
  const Eigen::Vector2d first = ((low - t.low) / t.cell).array().floor(),
                        last = ((high - t.low) / t.cell).array().ceil();
  lo = first.cwiseMax(0.0).cwiseMin(1e9).cast<int>();
  hi = last.cwiseMin(Eigen::Vector2d(t.nu - 1, t.nv - 1)).cwiseMax(-1.0).cast<int>();
}

}  // namespace

bool view_sees_any(const std::vector<PlaneTexture>& textures, const CameraView& view, const TextureParams& params) {
  Eigen::Vector2i first, last;
  for (const auto& t : textures) {
    visible_cells(t, view, params.max_range, first, last);
    if ((first.array() <= last.array()).all()) return true;
  }
  return false;
}

std::size_t PlaneTexture::seen_cells() const {
  return std::size_t(std::count_if(weight.begin(), weight.end(), [](double w) { return w > 0; }));
}

PlaneTexture blank_texture(const PlaneFrame& frame, const Eigen::Vector2d& low, const Eigen::Vector2d& high,
                           double cell) {
  PlaneTexture t;
  t.frame = frame;
  t.low = low;
  t.cell = cell;
  const Eigen::Vector2d size = (high - low).cwiseMax(0.0) / cell;
  t.nu = std::max(1, int(std::ceil(std::min(size.x(), double(kMaxCells)))));
  t.nv = std::max(1, int(std::ceil(std::min(size.y(), double(kMaxCells / std::size_t(t.nu))))));
  t.weight.assign(std::size_t(t.nu) * t.nv, 0.0);
  t.edge_sum.assign(t.weight.size(), 0.0);
  t.grey_sum.assign(t.weight.size(), 0.0);
  return t;
}

void add_view(std::vector<PlaneTexture>& textures, const CameraView& view,
              const std::vector<Eigen::Vector3f>& occluders, const TextureParams& p) {
  const Eigen::Vector3d camera = view.map_from_camera.translation();
  std::vector<Eigen::Vector2i> first(textures.size()), last(textures.size());
  bool any = false;
  for (std::size_t k = 0; k < textures.size(); ++k) {
    visible_cells(textures[k], view, p.max_range, first[k], last[k]);
    any = any || (first[k].array() <= last[k].array()).all();
  }
  if (!any) return;
  const DepthBuffer buffer = occluder_depths(view, occluders, p);
  const std::vector<float> grey = grey_image(view.image);
  const std::vector<float> edge = edge_image(grey, view.image.width, view.image.height);
  const Eigen::Isometry3d camera_from_map = view.map_from_camera.inverse();
  const double min_cos = std::cos(p.max_incidence_deg * M_PI / 180);
  const int w = view.image.width, h = view.image.height;
  for (std::size_t k = 0; k < textures.size(); ++k) {
    auto& t = textures[k];
    if ((first[k].array() > last[k].array()).any()) continue;
    // Rows side by side; each cell adds its views in image order whatever the threads.
    tbb::parallel_for(first[k].y(), last[k].y() + 1, [&](int iv) {
      for (int iu = first[k].x(); iu <= last[k].x(); ++iu) {
        const Eigen::Vector3d cell = t.frame.from_plane(t.low + t.cell * Eigen::Vector2d(iu + 0.5, iv + 0.5));
        const Eigen::Vector3d to_camera = camera - cell;
        const double range = to_camera.norm();
        if (range > p.max_range || t.frame.normal.dot(to_camera) < min_cos * range) continue;
        const Eigen::Vector3d c = camera_from_map * cell;
        if (c.z() < 0.1) continue;
        const double u = view.fx * c.x() / c.z() + view.cx, v = view.fy * c.y() / c.z() + view.cy;
        if (u < 0 || v < 0 || u > w - 1.001 || v > h - 1.001) continue;
        if (c.z() > buffer.at(u, v) + p.occlusion_tolerance) continue;
        const int x = int(u), y = int(v);
        const double fu = u - x, fv = v - y;
        const auto bilinear = [&](const std::vector<float>& image) {
          auto at = [&](int xx, int yy) { return double(image[std::size_t(yy) * w + xx]); };
          return (1 - fv) * ((1 - fu) * at(x, y) + fu * at(x + 1, y)) +
                 fv * ((1 - fu) * at(x, y + 1) + fu * at(x + 1, y + 1));
        };
        const double weight = 1.0 / std::pow(range, 4);
        const std::size_t i = std::size_t(iv) * t.nu + iu;
        t.edge_sum[i] += weight * bilinear(edge);
        t.grey_sum[i] += weight * bilinear(grey);
        t.weight[i] += weight;
      }
    });
  }
}

}  // namespace semap::texture
