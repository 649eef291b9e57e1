// The pairwise kernel of semap-register on a pair of simulated default-density scans of the
// default kitchen, from guesses off by the noise levels and more; the final error is
// reported beside the time (counters err_cm, err_deg, converged). `recovery` runs every method
// of register.method (the stage's defaults: 7 cm sample, start distance 1.5 m) from growing
// errors: the largest it recovers from is read off its rows.
#include <benchmark/benchmark.h>
#include <omp.h>
#include <pcl/registration/icp.h>

#ifdef SEMAP_HAVE_OPEN3D
#include <open3d/geometry/PointCloud.h>

#include "peers/open3d_cloud.hpp"
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#endif

#include <cmath>
#include <map>

#include "kitchen.hpp"
#include "pairwise.hpp"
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
  const PointCloud cloud = simulate::merge_sweeps(scan, true);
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

Eigen::Isometry3d guess_for(const Pair& p, double cm, double deg) {
  Eigen::Isometry3d guess = p.truth;
  guess.translation() += Eigen::Vector3d(cm / 100 / std::sqrt(2.0), -cm / 100 / std::sqrt(2.0), 0);
  guess.linear() = Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix() * guess.linear();
  return guess;
}

void report_error(benchmark::State& state, const Pair& p, const Eigen::Isometry3d& estimate) {
  const Eigen::Isometry3d error = p.truth.inverse() * estimate;
  state.counters["err_cm"] = error.translation().norm() * 100;
  state.counters["err_deg"] = std::abs(Eigen::AngleAxisd(error.linear()).angle()) * 180 / M_PI;
  state.counters["points"] = double(p.source.size());
}

// PCL's IterativeClosestPoint (6-DoF point to point), the paper's baseline: 30 iterations,
// correspondences up to 0.5 m (enough for the 5 cm / 2 degree guess).
void pcl_icp(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  const Pair& p = pair(double(state.range(3)) / 1000);
  auto convert = [](const PointCloud& c) {
    auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& q : c.points) out->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    return out;
  };
  const auto target = convert(p.target), source = convert(p.source);
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setInputTarget(target);
  icp.setInputSource(source);
  icp.setMaximumIterations(30);
  icp.setMaxCorrespondenceDistance(0.5);
  icp.setTransformationEpsilon(1e-10);
  const Eigen::Matrix4f guess = guess_for(p, double(state.range(1)), double(state.range(2))).matrix().cast<float>();
  pcl::PointCloud<pcl::PointXYZ> aligned;
  for (auto _ : state) icp.align(aligned, guess);
  Eigen::Isometry3d estimate;
  estimate.matrix() = icp.getFinalTransformation().cast<double>();
  report_error(state, p, estimate);
}

#ifdef SEMAP_HAVE_OPEN3D
// Open3D's registration_icp, point to plane (its best on these scenes), 30 iterations, 0.5 m.
void open3d_icp(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  const Pair& p = pair(double(state.range(3)) / 1000);
  const auto target = bench::to_open3d(p.target), source = bench::to_open3d(p.source);
  const Eigen::Matrix4d guess = guess_for(p, double(state.range(1)), double(state.range(2))).matrix();
  namespace reg = open3d::pipelines::registration;
  reg::RegistrationResult result;
  for (auto _ : state)
    result = reg::RegistrationICP(source, target, 0.5, guess, reg::TransformationEstimationPointToPlane(), reg::ICPConvergenceCriteria(1e-6, 1e-6, 30));
  Eigen::Isometry3d estimate;
  estimate.matrix() = result.transformation_;
  report_error(state, p, estimate);
}
BENCHMARK(open3d_icp)->ArgsProduct({{1, 2}, {5}, {2}, {0, 30}})->ArgNames({"threads", "cm", "deg", "voxel_mm"})->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

BENCHMARK(pcl_icp)->ArgsProduct({{2}, {5}, {2}, {0, 30}})->ArgNames({"threads", "cm", "deg", "voxel_mm"})->Unit(benchmark::kMillisecond)->UseRealTime();

// Arguments: method index (register_scans::Method), odometry error in cm and in degrees.
void recovery(benchmark::State& state) {
  const ThreadLimit limit(2);
  const Pair& p = pair(0.0);
  static std::map<int, std::pair<PointCloud, PointCloud>> sampled;
  auto& [target, source] = sampled[0];
  if (target.empty()) target = voxel_sample(p.target, 0.07), source = voxel_sample(p.source, 0.07);
  register_scans::PairwiseParams params;
  params.method = register_scans::Method(state.range(0));
  params.icp.start_distance = 1.5;
  params.icp.height_band = 0.05;
  params.icp.curvature_band = 1.0;
  const Eigen::Isometry3d guess = guess_for(p, double(state.range(1)), double(state.range(2)));
  register_scans::PairResult r;
  for (auto _ : state) r = register_scans::align_pair(target, source, guess, params);
  report_error(state, p, r.target_from_source);
  state.counters["converged"] = r.converged;
  state.counters["points"] = double(source.size());
  state.SetLabel(register_scans::method_name(params.method));
}
BENCHMARK(recovery)
    ->ArgsProduct({{0, 1, 2, 3}, {5}, {2}})
    ->ArgsProduct({{0, 1, 2, 3}, {20}, {5}})
    ->ArgsProduct({{0, 1, 2, 3}, {50}, {10}})
    ->ArgsProduct({{0, 1, 2, 3}, {75}, {15}})
    ->ArgsProduct({{0, 1, 2, 3}, {100}, {20}})
    ->ArgsProduct({{0, 1, 2, 3}, {150}, {30}})
    ->ArgNames({"method", "cm", "deg"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK(planar_icp)
    ->ArgsProduct({{1, 2}, {5}, {2}, {0, 30}})
    ->ArgsProduct({{2}, {20, 50}, {5, 10}, {30}})
    ->ArgNames({"threads", "cm", "deg", "voxel_mm"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
