#include "sensors.hpp"

#include <tbb/parallel_for.h>

#include <array>
#include <cmath>

#include "semap/common/random.hpp"

namespace semap::simulate {

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  // splitmix64 over the four words: well-mixed and independent of any library.
  std::uint64_t x = seed;
  for (std::uint64_t v : {a, b, c}) {
    x ^= v + 0x9e3779b97f4a7c15ULL + (x << 6) + (x >> 2);
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    x ^= x >> 31;
  }
  return x;
}

Sweep laser_sweep(const RayCaster& caster, const Eigen::Isometry3d& world_from_base, const LaserParams& p, std::uint64_t noise_seed) {
  const int lines = p.tilt_lines;
  std::vector<Sweep> per_line(static_cast<std::size_t>(lines));
  const double step = p.beams > 1 ? p.fov_deg / (p.beams - 1) : 0.0;
  const Eigen::Vector3f origin_world = (world_from_base * p.mount).cast<float>();
  const Eigen::Isometry3d base_from_world = world_from_base.inverse();
  tbb::parallel_for(0, lines, [&](int line) {
    Rng rng(stream_seed(noise_seed, std::uint64_t(line)));
    const double tilt = (lines > 1 ? p.tilt_min_deg + (p.tilt_max_deg - p.tilt_min_deg) * line / (lines - 1) : p.tilt_min_deg) * M_PI / 180;
    Sweep& out = per_line[std::size_t(line)];
    std::array<Eigen::Vector3f, 16> origins, dirs;
    origins.fill(origin_world);
    std::array<Hit, 16> hits;
    std::array<bool, 16> found{};
    std::array<double, 16> noise{};
    for (int beam0 = 0; beam0 < p.beams; beam0 += 16) {
      const int count = std::min(16, p.beams - beam0);
      for (int i = 0; i < count; ++i) {
        const double azimuth = (-p.fov_deg / 2 + step * (beam0 + i)) * M_PI / 180;
        // The fan is horizontal at tilt 0; a positive tilt raises it.
        const Eigen::Vector3d dir_base =
            p.planar_fan ? Eigen::Vector3d(std::cos(tilt) * std::cos(azimuth), std::sin(azimuth), std::sin(tilt) * std::cos(azimuth))
                         : Eigen::Vector3d(std::cos(tilt) * std::cos(azimuth), std::cos(tilt) * std::sin(azimuth), std::sin(tilt));
        dirs[i] = (world_from_base.linear() * dir_base).cast<float>();
        noise[i] = rng.normal(0.0, p.range_sigma);  // drawn for every beam: the stream does not depend on hits
      }
      caster.cast16(origins.data(), dirs.data(), count, 0.0f, float(p.max_range), hits.data(), found.data());
      for (int i = 0; i < count; ++i) {
        if (!found[i]) continue;
        const double range = hits[i].distance + noise[i];
        if (range < p.min_range || range > p.max_range) continue;
        const Eigen::Vector3d point_world = origin_world.cast<double>() + range * dirs[i].cast<double>();
        out.points.push_back((base_from_world * point_world).cast<float>());
        out.link.push_back(hits[i].link);
        out.line.push_back(std::uint16_t(line));
      }
    }
  });
  Sweep sweep;
  sweep.sensor_origin = p.mount.cast<float>();
  for (auto& l : per_line) {
    sweep.points.insert(sweep.points.end(), l.points.begin(), l.points.end());
    sweep.link.insert(sweep.link.end(), l.link.begin(), l.link.end());
    sweep.line.insert(sweep.line.end(), l.line.begin(), l.line.end());
  }
  return sweep;
}

Eigen::Isometry3d camera_pose(const CameraParams& p, double pan_deg, double tilt_deg) {
  // Body frame x forward, y left, z up; optical frame z forward, x right, y down.
  Eigen::Matrix3d optical_in_body;
  optical_in_body << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = p.head;
  pose.linear() = (Eigen::AngleAxisd(pan_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(-tilt_deg * M_PI / 180, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix() *
                  optical_in_body;
  return pose;
}

std::vector<std::uint8_t> render(const RayCaster& caster, const Eigen::Isometry3d& world_from_camera, const CameraParams& p,
                                 std::uint64_t noise_seed) {
  std::vector<std::uint8_t> image(std::size_t(p.width) * p.height * 3, 0);
  const Eigen::Vector3f origin = world_from_camera.translation().cast<float>();
  const Eigen::Matrix3f rotation = world_from_camera.linear().cast<float>();
  tbb::parallel_for(0, p.height, [&](int v) {
    Rng rng(stream_seed(noise_seed, std::uint64_t(v)));
    std::array<Eigen::Vector3f, 16> origins, rays;
    origins.fill(origin);
    std::array<Hit, 16> hits;
    std::array<bool, 16> found{};
    for (int u0 = 0; u0 < p.width; u0 += 16) {
      const int count = std::min(16, p.width - u0);
      for (int i = 0; i < count; ++i)
        rays[i] = rotation * Eigen::Vector3f(float((u0 + i - p.cx) / p.fx), float((v - p.cy) / p.fy), 1.f).normalized();
      caster.cast16(origins.data(), rays.data(), count, 0.05f, 50.f, hits.data(), found.data());
      for (int i = 0; i < count; ++i) {
        std::uint8_t* px = &image[(std::size_t(v) * p.width + u0 + i) * 3];
        const double noise = rng.normal(0.0, p.noise_sigma);  // drawn for every pixel: the stream does not depend on hits
        if (!found[i]) continue;
        const Hit& hit = hits[i];
        const double shade = 0.55 + 0.45 * std::abs(double(hit.normal.dot(rays[i])));
        const int channels[3] = {int((hit.rgb >> 16) & 255), int((hit.rgb >> 8) & 255), int(hit.rgb & 255)};
        for (int k = 0; k < 3; ++k) px[k] = std::uint8_t(std::clamp(std::lround(channels[k] * shade + noise), 0L, 255L));
      }
    }
  });
  return image;
}

}  // namespace semap::simulate
