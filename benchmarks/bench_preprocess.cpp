// Preprocessing kernels against the peers on the same cloud: semap's statistical outlier
// removal and PCA normals versus PCL's StatisticalOutlierRemoval / NormalEstimationOMP and
// Open3D's RemoveStatisticalOutliers / EstimateNormals, at 1 and 2 threads.
// Cloud: the synthetic room corner at the paper's scan size (about 120 000 points).
#include <benchmark/benchmark.h>
#include <omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_types.h>

#ifdef SEMAP_HAVE_OPEN3D
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#endif

#include "generate_cloud.hpp"
#include "preprocess.hpp"
#include "semap/common/threads.hpp"

namespace {

constexpr int kNeighbours = 20;
constexpr double kStddevMul = 1.0;

const semap::PointCloud& cloud() {
  static const semap::PointCloud c = [] {
    semap::generate_cloud::Params params;
    params.points = 120000;
    params.seed = 1;
    semap::generate_cloud::Truth truth;
    return semap::generate_cloud::generate(params, truth);
  }();
  return c;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_cloud() {
  static const auto c = [] {
    auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : cloud().points) out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    out->sensor_origin_ = Eigen::Vector4f(cloud().sensor_origin.x(), cloud().sensor_origin.y(), cloud().sensor_origin.z(), 0);
    return out;
  }();
  return c;
}

void semap_outliers(benchmark::State& state) {
  const semap::ThreadLimit limit(int(state.range(0)));
  std::size_t kept = 0;
  for (auto _ : state) kept = semap::preprocess::statistical_outliers(cloud(), kNeighbours, kStddevMul).kept.size();
  state.counters["kept"] = double(kept);
  state.counters["points"] = double(cloud().size());
}

void semap_normals(benchmark::State& state) {
  const semap::ThreadLimit limit(int(state.range(0)));
  semap::PointCloud c = cloud();
  for (auto _ : state) semap::preprocess::estimate_normals(c, semap::preprocess::NormalSearch::Knn, kNeighbours, 0);
}

void pcl_outliers(benchmark::State& state) {
  // PCL's filter is single-threaded; the argument only keeps the table aligned.
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> filter;
  filter.setInputCloud(pcl_cloud());
  filter.setMeanK(kNeighbours);
  filter.setStddevMulThresh(kStddevMul);
  pcl::PointCloud<pcl::PointXYZ> out;
  for (auto _ : state) filter.filter(out);
  state.counters["kept"] = double(out.size());
}

void pcl_normals(benchmark::State& state) {
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimator(unsigned(state.range(0)));
  estimator.setInputCloud(pcl_cloud());
  estimator.setKSearch(kNeighbours);
  estimator.setViewPoint(cloud().sensor_origin.x(), cloud().sensor_origin.y(), cloud().sensor_origin.z());
  pcl::PointCloud<pcl::Normal> out;
  for (auto _ : state) estimator.compute(out);
}

#ifdef SEMAP_HAVE_OPEN3D
const open3d::geometry::PointCloud& open3d_cloud() {
  static const auto c = [] {
    open3d::geometry::PointCloud out;
    for (const auto& p : cloud().points) out.points_.push_back(p.cast<double>());
    return out;
  }();
  return c;
}

void open3d_outliers(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  std::size_t kept = 0;
  for (auto _ : state) kept = std::get<1>(open3d_cloud().RemoveStatisticalOutliers(kNeighbours, kStddevMul)).size();
  state.counters["kept"] = double(kept);
}

void open3d_normals(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  open3d::geometry::PointCloud c = open3d_cloud();
  for (auto _ : state) {
    c.normals_.clear();
    c.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(kNeighbours), false);
  }
}
BENCHMARK(open3d_outliers)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(open3d_normals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

BENCHMARK(semap_outliers)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(pcl_outliers)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(semap_normals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(pcl_normals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
