// Colourisation of one default scan pose (about 121 000 points, 24 images of 640x480) at 1 and
// 2 threads. Neither PCL nor Open3D colours laser points from posed images, so there is no
// peer row; PNG decoding, the part a reader pays too, is measured beside it.
#include <benchmark/benchmark.h>

#include "colorize.hpp"
#include "kitchen.hpp"
#include "raycaster.hpp"
#include "semap/common/threads.hpp"
#include "simulate.hpp"

namespace {

using namespace semap;

struct Input {
  RawScan scan;
  std::vector<Image> images;
};

const Input& input() {
  static const Input in = [] {
    const simulate::Scene scene = simulate::generate_kitchen({});
    const simulate::RayCaster caster(scene);
    const simulate::ScanParams params;
    const auto sim = simulate::simulate_scan(caster, {2.5, 2.5, 0.3}, params, Eigen::Isometry3d::Identity(), 1, 0);
    Input out;
    for (std::size_t k = 0; k < sim.sweeps.size(); ++k) out.scan.sweeps.push_back({sim.sweeps[k].points, sim.sweeps[k].sensor_origin, sim.base_from_sweep[k]});
    for (const auto& image : sim.images) {
      RawImage raw;
      raw.sweep = image.sweep;
      raw.width = params.camera.width;
      raw.height = params.camera.height;
      raw.fx = params.camera.fx;
      raw.fy = params.camera.fy;
      raw.cx = params.camera.cx;
      raw.cy = params.camera.cy;
      raw.base_from_camera = image.base_from_camera;
      raw.png = encode_png(Image{raw.width, raw.height, image.rgb});
      out.scan.images.push_back(raw);
      out.images.push_back(Image{raw.width, raw.height, image.rgb});
    }
    return out;
  }();
  return in;
}

void semap_colorize(benchmark::State& state) {
  const ThreadLimit limit(int(state.range(0)));
  colorize::Report report;
  for (auto _ : state) benchmark::DoNotOptimize(colorize::colorize(input().scan, input().images, colorize::Params{}, report));
  state.counters["points"] = double(report.points);
  state.counters["seen"] = double(report.seen);
}

void decode_images(benchmark::State& state) {
  for (auto _ : state)
    for (const auto& raw : input().scan.images) benchmark::DoNotOptimize(decode_png(raw.png, "bench"));
}

BENCHMARK(semap_colorize)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(decode_images)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
