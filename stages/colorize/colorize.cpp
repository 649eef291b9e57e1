#include "colorize.hpp"

#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

#include "semap/common/error.hpp"

namespace semap::colorize {
namespace {

// One image's verdict per point: the pixel colour, or nothing (not in view, or hidden).
struct ImageSamples {
  std::vector<std::uint32_t> rgb;
  std::vector<std::uint8_t> state;  // 0 out of view, 1 seen, 2 in view but hidden
};

ImageSamples sample(const std::vector<Eigen::Vector3f>& points, const RawImage& raw, const Image& image,
                    const Eigen::Isometry3d& scan_from_camera, const Params& p) {
  const Eigen::Isometry3f camera_from_scan = scan_from_camera.inverse().cast<float>();
  const int w = image.width, h = image.height;
  std::vector<float> depth(std::size_t(w) * h, std::numeric_limits<float>::infinity());
  std::vector<Eigen::Vector3f> in_camera(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) in_camera[i] = camera_from_scan * points[i];
  auto pixel = [&](const Eigen::Vector3f& c, int& u, int& v) {
    if (c.z() < p.min_depth) return false;
    u = int(std::lround(raw.fx * c.x() / c.z() + raw.cx));
    v = int(std::lround(raw.fy * c.y() / c.z() + raw.cy));
    return u >= 0 && v >= 0 && u < w && v < h;
  };
  // Depth buffer of the scan's own points, each splatted over a small square.
  for (const auto& c : in_camera) {
    int u, v;
    if (!pixel(c, u, v)) continue;
    for (int dv = -p.splat_radius; dv <= p.splat_radius; ++dv)
      for (int du = -p.splat_radius; du <= p.splat_radius; ++du) {
        const int x = u + du, y = v + dv;
        if (x < 0 || y < 0 || x >= w || y >= h) continue;
        float& d = depth[std::size_t(y) * w + x];
        d = std::min(d, c.z());
      }
  }
  ImageSamples out;
  out.rgb.assign(points.size(), 0);
  out.state.assign(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    int u, v;
    if (!pixel(in_camera[i], u, v)) continue;
    const float nearest = depth[std::size_t(v) * w + u];
    if (in_camera[i].z() > nearest + p.occlusion_tolerance) {
      out.state[i] = 2;
      continue;
    }
    const std::uint8_t* px = image.at(u, v);
    out.rgb[i] = pack_rgb(px[0], px[1], px[2]);
    out.state[i] = 1;
  }
  return out;
}

}  // namespace

PointCloud colorize(const RawScan& scan, const std::vector<Image>& images, const Params& p, Report& report) {
  if (images.size() != scan.images.size()) throw InternalError("colorize: decoded images do not match the scan's");
  if (scan.images.empty() && !p.geometry_without_images)
    throw InputError("", "the scan has no images: nothing to take colour from (colorize.without_images = \"geometry\" passes the geometry on)");
  PointCloud cloud;
  std::vector<std::uint32_t> sweep_bits;
  if (scan.sweeps.size() > 256) throw InputError("", "more than 256 sweeps in one scan");
  for (std::size_t k = 0; k < scan.sweeps.size(); ++k) {
    const Eigen::Isometry3f scan_from_sweep = scan.sweeps[k].base_from_sweep.cast<float>();
    for (const auto& point : scan.sweeps[k].points) {
      cloud.points.push_back(scan_from_sweep * point);
      sweep_bits.push_back(std::uint32_t(k) << kFlagSweepShift);
    }
  }
  if (!scan.sweeps.empty()) cloud.sensor_origin = scan.sweeps.front().base_from_sweep.cast<float>() * scan.sweeps.front().sensor_origin;
  cloud.width = std::uint32_t(cloud.size());
  const std::size_t n = cloud.size();

  std::vector<ImageSamples> samples(images.size());
  tbb::parallel_for(std::size_t(0), images.size(), [&](std::size_t j) {
    const RawImage& raw = scan.images[j];
    if (images[j].width != raw.width || images[j].height != raw.height)
      throw InputError("", "image " + std::to_string(j) + " is " + std::to_string(images[j].width) + "x" + std::to_string(images[j].height) +
                               " but its header says " + std::to_string(raw.width) + "x" + std::to_string(raw.height));
    const Eigen::Isometry3d scan_from_camera = scan.sweeps[std::size_t(raw.sweep)].base_from_sweep * raw.base_from_camera;
    samples[j] = sample(cloud.points, raw, images[j], scan_from_camera, p);
  });

  report = Report{};
  report.points = n;
  cloud.flags = std::move(sweep_bits);
  if (images.empty()) return cloud;  // no rgb field: "no colour", not black
  // Averages in image order, so the result does not depend on the thread count.
  cloud.rgb.assign(n, 0);
  std::size_t sightings = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t r = 0, g = 0, b = 0, count = 0;
    bool hidden = false;
    for (const auto& s : samples) {
      if (s.state[i] == 2) hidden = true;
      if (s.state[i] != 1) continue;
      r += (s.rgb[i] >> 16) & 255;
      g += (s.rgb[i] >> 8) & 255;
      b += s.rgb[i] & 255;
      ++count;
    }
    if (count == 0) {
      report.occluded += hidden;
      continue;
    }
    cloud.rgb[i] = pack_rgb(std::uint8_t((r + count / 2) / count), std::uint8_t((g + count / 2) / count), std::uint8_t((b + count / 2) / count));
    cloud.flags[i] |= kFlagColourSeen;
    ++report.seen;
    sightings += count;
  }
  report.images_per_seen_point = report.seen ? double(sightings) / double(report.seen) : 0.0;
  return cloud;
}

}  // namespace semap::colorize
