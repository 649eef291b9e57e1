// Planar ICP (work in progress for semap-register) on a pair of simulated default-density scans
// of the default kitchen, from odometry guesses off by the three noise levels; the
// final error is reported beside the time (counters err_cm, err_deg, converged).
#include <benchmark/benchmark.h>

#include <cmath>

#include "kitchen.hpp"
#include "planar_icp.hpp"
#include "preprocess.hpp"
#include "raycaster.hpp"
#include "semap/common/threads.hpp"
#include "simulate.hpp"

namespace {

using namespace semap;

PointCloud scan_at(const simulate::RayCaster& caster, const simulate::Pose2& pose, std::uint64_t seed, double voxel) {
  simulate::ScanParams params;
  params.images = false;
  params.turn_sigma_deg = 0;
  const auto scan = simulate::simulate_scan(caster, pose, params, Eigen::Isometry3d::Identity(), seed, 0);
  PointCloud cloud;
  for (std::size_t k = 0; k < scan.sweeps.size(); ++k)
    for (const auto& p : scan.sweeps[k].points) cloud.points.push_back((scan.true_base_from_sweep[k] * p.cast<double>()).cast<float>());
  cloud.width = std::uint32_t(cloud.size());
  preprocess::Params pp;
  pp.voxel_size = voxel;
  preprocess::Report report;
  return preprocess::run(cloud, pp, report);
}

struct Pair {
  PointCloud target, source;
  Eigen::Isometry3d truth;
};

const Pair& pair(double voxel) {
  static std::map<double, Pair> pairs;
  auto it = pairs.find(voxel);
  if (it == pairs.end()) {
    const simulate::Scene scene = simulate::generate_kitchen({});
    const simulate::RayCaster caster(scene);
    const simulate::Pose2 a{2.0, 2.4, 0.3}, b{2.9, 2.1, 1.2};
    Pair p{scan_at(caster, a, 1, voxel), scan_at(caster, b, 2, voxel), simulate::to_isometry(a).inverse() * simulate::to_isometry(b)};
    it = pairs.emplace(voxel, std::move(p)).first;
  }
  return it->second;
}

// Arguments: threads, odometry error in cm, in degrees, voxel size in mm.
void planar_icp(benchmark::State& state) {
  const ThreadLimit limit(int(state.range(0)));
  const Pair& p = pair(double(state.range(3)) / 1000);
  Eigen::Isometry3d guess = p.truth;
  const double cm = double(state.range(1)) / 100, deg = double(state.range(2));
  guess.translation() += Eigen::Vector3d(cm / std::sqrt(2.0), -cm / std::sqrt(2.0), 0);
  guess.linear() = Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix() * guess.linear();
  register_scans::PlanarIcpParams params;
  params.start_distance = std::max(0.5, 2 * cm + 0.1);
  register_scans::PairResult r;
  for (auto _ : state) r = register_scans::planar_icp(p.target, p.source, guess, params);
  const Eigen::Isometry3d error = p.truth.inverse() * r.target_from_source;
  state.counters["err_cm"] = error.translation().norm() * 100;
  state.counters["err_deg"] = std::abs(Eigen::AngleAxisd(error.linear()).angle()) * 180 / M_PI;
  state.counters["converged"] = r.converged;
  state.counters["iterations"] = r.iterations;
  state.counters["points"] = double(p.source.size());
}

BENCHMARK(planar_icp)
    ->ArgsProduct({{1, 2}, {5}, {2}, {0, 30}})
    ->ArgsProduct({{2}, {20, 50}, {5, 10}, {30}})
    ->ArgNames({"threads", "cm", "deg", "voxel_mm"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
