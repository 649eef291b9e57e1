// The articulation fit of one opening (semap-interact's kernel): rigid, prismatic and revolute
// models by RANSAC and least squares, chosen by BIC, on a simulated door (100 poses) and drawer
// (50 poses) with 1 cm noise, beside PCL's own RANSAC models for the same two fits
// (SACMODEL_LINE and SACMODEL_CIRCLE3D, 500 iterations, 3 cm threshold, refined).
#include <benchmark/benchmark.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_circle3d.h>
#include <pcl/sample_consensus/sac_model_line.h>

#include <cmath>

#include "articulation.hpp"
#include "semap/common/random.hpp"

namespace {

using namespace semap;

std::vector<Eigen::Vector3d> trajectory(bool door) {
  Rng rng(7);
  std::vector<Eigen::Vector3d> x;
  if (door)
    for (double a = 0; a <= 1.5; a += 0.01 / 0.6) x.emplace_back(0.6 * std::cos(a), 0.6 * std::sin(a), 0.9);
  else
    for (double s = 0; s <= 0.45; s += 0.01) x.emplace_back(0.5 - s, 0.1, 0.7);
  for (auto& p : x) p += Eigen::Vector3d(rng.normal(0, 0.01), rng.normal(0, 0.01), rng.normal(0, 0.01));
  return x;
}

void semap_fit(benchmark::State& state) {
  const auto x = trajectory(state.range(0) == 1);
  interact::JointType type{};
  for (auto _ : state) type = interact::fit_articulation(x, interact::Params{}, 1).type;
  state.counters["revolute"] = type == interact::JointType::Revolute;
  state.counters["poses"] = double(x.size());
}

void pcl_fit(benchmark::State& state) {
  const auto x = trajectory(state.range(0) == 1);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : x) cloud->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  std::size_t line_inliers = 0, circle_inliers = 0;
  for (auto _ : state) {
    for (int model = 0; model < 2; ++model) {
      pcl::SampleConsensusModel<pcl::PointXYZ>::Ptr m;
      if (model == 0) m = std::make_shared<pcl::SampleConsensusModelLine<pcl::PointXYZ>>(cloud);
      else m = std::make_shared<pcl::SampleConsensusModelCircle3D<pcl::PointXYZ>>(cloud);
      pcl::RandomSampleConsensus<pcl::PointXYZ> sac(m, 0.03);
      sac.setMaxIterations(500);
      sac.computeModel();
      sac.refineModel();
      std::vector<int> inliers;
      sac.getInliers(inliers);
      (model == 0 ? line_inliers : circle_inliers) = inliers.size();
    }
  }
  state.counters["line_inliers"] = double(line_inliers);
  state.counters["circle_inliers"] = double(circle_inliers);
}

}  // namespace

BENCHMARK(semap_fit)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(pcl_fit)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_MAIN();
