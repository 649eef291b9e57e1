// Simulator kernels against a peer on the same scene and rays: semap's Embree ray caster and
// Open3D's RaycastingScene (also Embree-based) casting one tilting-laser sweep of the default
// kitchen; plus the whole sweep (noise, frames) and one camera image, at 1 and 2 threads.
#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>

#ifdef SEMAP_HAVE_OPEN3D
#include <open3d/core/Tensor.h>
#include <open3d/t/geometry/RaycastingScene.h>
#endif

#include "kitchen.hpp"
#include "poses.hpp"
#include "raycaster.hpp"
#include "semap/common/threads.hpp"
#include "sensors.hpp"
#include "urdf_scene.hpp"

namespace {

using namespace semap::simulate;

const Scene& scene() {
  static const Scene s = generate_kitchen({});
  return s;
}
const RayCaster& caster() {
  static const RayCaster c(scene());
  return c;
}
const Eigen::Isometry3d& base() {
  static const Eigen::Isometry3d b = to_isometry({2.5, 2.5, 0.3});
  return b;
}

// The rays of one default sweep: 28 fans of 1081 beams from the laser's centre.
std::vector<std::pair<Eigen::Vector3f, Eigen::Vector3f>> sweep_rays() {
  const LaserParams p;
  std::vector<std::pair<Eigen::Vector3f, Eigen::Vector3f>> rays;
  const Eigen::Vector3f origin = (base() * p.mount).cast<float>();
  for (int line = 0; line < p.tilt_lines; ++line) {
    const double tilt = (p.tilt_min_deg + (p.tilt_max_deg - p.tilt_min_deg) * line / (p.tilt_lines - 1)) * M_PI / 180;
    for (int b = 0; b < p.beams; ++b) {
      const double az = (-p.fov_deg / 2 + p.fov_deg * b / (p.beams - 1)) * M_PI / 180;
      const Eigen::Vector3d d(std::cos(tilt) * std::cos(az), std::cos(tilt) * std::sin(az), std::sin(tilt));
      rays.emplace_back(origin, (base().linear() * d).cast<float>());
    }
  }
  return rays;
}

// Packets of 16 neighbouring beams, as the sensors cast them.
void semap_raycast(benchmark::State& state) {
  const semap::ThreadLimit limit(int(state.range(0)));
  const auto rays = sweep_rays();
  std::vector<Eigen::Vector3f> origins, directions;
  for (const auto& [o, d] : rays) {
    origins.push_back(o);
    directions.push_back(d);
  }
  std::vector<Hit> hits(rays.size());
  std::vector<char> found(rays.size() + 16);
  for (auto _ : state) {
    tbb::parallel_for(std::size_t(0), (rays.size() + 15) / 16, [&](std::size_t b) {
      const std::size_t i = 16 * b;
      bool flags[16];
      caster().cast16(&origins[i], &directions[i], int(std::min<std::size_t>(16, rays.size() - i)), 0, 30, &hits[i], flags);
      found[i] = flags[0];
    });
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations() * rays.size()));
}

// One ray at a time, for comparison.
void semap_raycast_single(benchmark::State& state) {
  const semap::ThreadLimit limit(int(state.range(0)));
  const auto rays = sweep_rays();
  std::vector<float> hits(rays.size());
  for (auto _ : state) {
    tbb::parallel_for(std::size_t(0), rays.size(), [&](std::size_t i) {
      Hit hit;
      hits[i] = caster().cast(rays[i].first, rays[i].second, 0, 30, hit) ? hit.distance : -1;
    });
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations() * rays.size()));
}

void semap_laser_sweep(benchmark::State& state) {
  const semap::ThreadLimit limit(int(state.range(0)));
  std::size_t points = 0;
  for (auto _ : state) points = laser_sweep(caster(), base(), LaserParams{}, 1).points.size();
  state.counters["points"] = double(points);
}

void semap_camera_image(benchmark::State& state) {
  const semap::ThreadLimit limit(int(state.range(0)));
  const CameraParams p;
  for (auto _ : state) benchmark::DoNotOptimize(render(caster(), base() * camera_pose(p, 0, -20), p, 1));
}

#ifdef SEMAP_HAVE_OPEN3D
void open3d_raycast(benchmark::State& state) {
  namespace core = open3d::core;
  const TriangleSoup soup = tessellate(scene());
  std::vector<float> vertices;
  for (const auto& v : soup.vertices) vertices.insert(vertices.end(), {v.x(), v.y(), v.z()});
  std::vector<std::uint32_t> triangles;
  for (const auto& t : soup.triangles) triangles.insert(triangles.end(), {std::uint32_t(t.x()), std::uint32_t(t.y()), std::uint32_t(t.z())});
  open3d::t::geometry::RaycastingScene o3d;
  o3d.AddTriangles(core::Tensor(vertices, {std::int64_t(soup.vertices.size()), 3}, core::Float32),
                   core::Tensor(triangles, {std::int64_t(soup.triangles.size()), 3}, core::UInt32));
  const auto rays = sweep_rays();
  std::vector<float> flat;
  for (const auto& [o, d] : rays) flat.insert(flat.end(), {o.x(), o.y(), o.z(), d.x(), d.y(), d.z()});
  const core::Tensor tensor(flat, {std::int64_t(rays.size()), 6}, core::Float32);
  for (auto _ : state) benchmark::DoNotOptimize(o3d.CastRays(tensor, int(state.range(0))));
  state.SetItemsProcessed(std::int64_t(state.iterations() * rays.size()));
}
BENCHMARK(open3d_raycast)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

// Typing a URDF scene of N links (issue 30: 100 000 links took 224 s): a flat grid of counter
// blocks, each with a board on top and a drawer with its handle, under one root. Near-linear
// scaling is the target: the time per link should stay about flat from 1 000 to 100 000.
std::string grid_urdf(int blocks) {
  std::string urdf = "<robot name=\"grid\"><link name=\"root\"/>";
  auto link = [&](const std::string& name, const std::string& size) {
    urdf += "<link name=\"" + name + "\"><visual><geometry><box size=\"" + size + "\"/></geometry></visual></link>";
  };
  auto joint = [&](const std::string& type, const std::string& parent, const std::string& child, double x, double y, double z) {
    urdf += "<joint name=\"" + child + "_j\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
            "\"/><origin xyz=\"" + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) +
            "\"/><axis xyz=\"1 0 0\"/><limit lower=\"0\" upper=\"0.4\" effort=\"1\" velocity=\"1\"/></joint>";
  };
  for (int b = 0; b < blocks; ++b) {
    const double x = 0.7 * (b % 200), y = 1.5 * (b / 200);
    const std::string n = std::to_string(b);
    link("block" + n, "0.6 0.6 0.8");
    joint("fixed", "root", "block" + n, x, y, 0.4);
    link("top" + n, "0.62 0.62 0.03");
    joint("fixed", "root", "top" + n, x, y, 0.815);
    link("drawer" + n, "0.02 0.5 0.3");
    joint("prismatic", "block" + n, "drawer" + n, 0.31, 0, 0.1);
    link("handle" + n, "0.02 0.3 0.02");
    joint("fixed", "drawer" + n, "handle" + n, 0.03, 0, 0);
  }
  return urdf + "</robot>";
}

void semap_classify_links(benchmark::State& state) {
  const std::string urdf = grid_urdf(int(state.range(0)) / 4);
  const semap::simulate::Scene parsed = semap::simulate::scene_from_urdf(urdf, "grid.urdf");
  for (auto _ : state) {
    semap::simulate::Scene scene = parsed;
    semap::simulate::classify(scene);
    benchmark::DoNotOptimize(scene.links.data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * state.range(0));
}
BENCHMARK(semap_classify_links)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(semap_raycast)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(semap_raycast_single)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(semap_laser_sweep)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(semap_camera_image)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
