// The paper's registration job: the 13 scans of one simulated dataset (about 120 000 points
// each, odometry 5 cm / 2 degrees off) registered into one map, by semap-register's algorithm
// and by the peers' own functions used as their tutorials do: each scan, from its odometry
// guess, to the map of the scans before it. Every run starts from the same preprocessed scans
// (normals, curvature) and guesses; file reading is not timed. Counters: errors of
// map-from-scan relative to the first scan against the simulator's truth (median and worst).
// The dataset: SEMAP_BENCH_DATASET (a folder with dataset/ and preprocessed/, as
// pipelines/registration_sweep.toml writes runs/registration_sweep/odometry-5cm).
#include <benchmark/benchmark.h>
#include <omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/registration/icp.h>

#ifdef SEMAP_HAVE_OPEN3D
#include <open3d/geometry/PointCloud.h>

#include "peers/open3d_cloud.hpp"
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#endif

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "register.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/threads.hpp"

namespace {

namespace fs = std::filesystem;
using namespace semap;

struct Job {
  std::vector<PointCloud> scans;
  std::vector<Eigen::Isometry3d> odometry, truth;
  std::size_t points = 0;
};

const Job& job() {
  static const Job loaded = [] {
    Job j;
    const char* root = std::getenv("SEMAP_BENCH_DATASET");
    if (!root) throw std::runtime_error("set SEMAP_BENCH_DATASET (see benchmarks/run_register.py)");
    std::vector<fs::path> raw;
    for (const auto& e : fs::directory_iterator(fs::path(root) / "dataset/scans")) raw.push_back(e.path());
    std::sort(raw.begin(), raw.end());
    for (const auto& path : raw) {
      const RawScan scan = read_raw_scan(path);
      j.odometry.push_back(planar_isometry(scan.odometry_x, scan.odometry_y, scan.odometry_yaw));
      const auto t = H5File::open_read(fs::path(root) / "dataset/truth" / path.filename()).read<double>("/true_pose").data;
      j.truth.push_back(planar_isometry(t[0], t[1], t[2]));
      j.scans.push_back(read_pcd(fs::path(root) / "preprocessed" / (path.stem().string() + ".pcd")));
      j.points += j.scans.back().size();
    }
    return j;
  }();
  return loaded;
}

void report(benchmark::State& state, const std::vector<Eigen::Isometry3d>& estimate) {
  const Job& j = job();
  std::vector<double> cm, deg;
  for (std::size_t i = 1; i < estimate.size(); ++i) {
    const Eigen::Isometry3d e = (j.truth[0].inverse() * j.truth[i]).inverse() * (estimate[0].inverse() * estimate[i]);
    cm.push_back(e.translation().norm() * 100);
    deg.push_back(std::abs(std::atan2(e.linear()(1, 0), e.linear()(0, 0))) * 180 / M_PI);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  state.counters["err_cm_median"] = median(cm);
  state.counters["err_cm_worst"] = *std::max_element(cm.begin(), cm.end());
  state.counters["err_deg_median"] = median(deg);
  state.counters["err_deg_worst"] = *std::max_element(deg.begin(), deg.end());
  state.counters["scans"] = double(estimate.size());
  state.counters["points_per_scan"] = double(j.points) / double(j.scans.size());
}

// semap-register's algorithm as the stage runs it (defaults: 7 cm sample, local step, scan to
// map, pairs and pose graph). Argument: threads; pose graph on or off.
void semap_register(benchmark::State& state) {
  const ThreadLimit limit(int(state.range(0)));
  register_scans::RegisterParams params;
  params.pose_graph = state.range(1) != 0;
  params.pairwise.icp.height_band = 0.05;
  params.pairwise.icp.curvature_band = 1.0;
  params.pairwise.icp.start_distance = 1.5;
  std::vector<Eigen::Isometry3d> estimate;
  for (auto _ : state) {
    const auto result = register_scans::register_poses(job().scans, job().odometry, params);
    estimate.clear();
    for (const auto& s : result.scans) estimate.push_back(s.map_from_scan);
  }
  report(state, estimate);
}
BENCHMARK(semap_register)->ArgsProduct({{1, 2}, {0, 1}})->ArgNames({"threads", "pose_graph"})->Unit(benchmark::kMillisecond)->UseRealTime();

// PCL: VoxelGrid, then IterativeClosestPoint (point to point) or IterativeClosestPointWithNormals
// (point to plane) of each scan to the voxelised map of the scans before it. Coarse to fine as
// semap: correspondences up to 0.5, 0.25 and 0.1 m, iterations as given at each.
template <class Point>
typename pcl::PointCloud<Point>::Ptr to_pcl(const PointCloud& c) {
  auto out = std::make_shared<pcl::PointCloud<Point>>();
  for (std::size_t i = 0; i < c.size(); ++i) {
    Point p;
    p.x = c.points[i].x(), p.y = c.points[i].y(), p.z = c.points[i].z();
    if constexpr (std::is_same_v<Point, pcl::PointNormal>) p.getNormalVector3fMap() = c.normals[i];
    out->push_back(p);
  }
  return out;
}

template <class Point, class Icp>
void pcl_job(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  const float leaf = float(state.range(1)) / 1000;
  const int iterations = int(state.range(2));
  std::vector<Eigen::Isometry3d> estimate;
  for (auto _ : state) {
    estimate.assign(1, job().odometry[0]);
    auto sample = [&](const typename pcl::PointCloud<Point>::Ptr& in) {
      auto out = std::make_shared<pcl::PointCloud<Point>>();
      pcl::VoxelGrid<Point> grid;
      grid.setLeafSize(leaf, leaf, leaf);
      grid.setInputCloud(in);
      grid.filter(*out);
      return out;
    };
    auto map = std::make_shared<pcl::PointCloud<Point>>();
    pcl::transformPointCloudWithNormals(*sample(to_pcl<Point>(job().scans[0])), *map, job().odometry[0].matrix().cast<float>());
    for (std::size_t i = 1; i < job().scans.size(); ++i) {
      const auto source = sample(to_pcl<Point>(job().scans[i]));
      Icp icp;
      icp.setInputTarget(map);
      icp.setInputSource(source);
      icp.setTransformationEpsilon(1e-8);
      Eigen::Matrix4f guess = job().odometry[i].matrix().cast<float>();
      pcl::PointCloud<Point> aligned;
      for (const double distance : {0.5, 0.25, 0.1}) {
        icp.setMaxCorrespondenceDistance(distance);
        icp.setMaximumIterations(iterations);
        icp.align(aligned, guess);
        guess = icp.getFinalTransformation();
      }
      Eigen::Isometry3d pose;
      pose.matrix() = guess.cast<double>();
      estimate.push_back(pose);
      pcl::PointCloud<Point> placed;
      pcl::transformPointCloudWithNormals(*source, placed, guess);
      *map += placed;
      map = sample(map);
    }
  }
  report(state, estimate);
}
void pcl_icp_job(benchmark::State& state) { pcl_job<pcl::PointNormal, pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal>>(state); }
void pcl_icp_normals_job(benchmark::State& state) {
  pcl_job<pcl::PointNormal, pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>>(state);
}
BENCHMARK(pcl_icp_job)->ArgsProduct({{2}, {50, 100}, {10}})->ArgNames({"threads", "voxel_mm", "icp_it"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(pcl_icp_normals_job)->ArgsProduct({{2}, {50, 100}, {10}})->ArgNames({"threads", "voxel_mm", "icp_it"})->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef SEMAP_HAVE_OPEN3D
// Open3D: VoxelDownSample, then RegistrationICP point to plane (its tutorial's multi-scale
// ICP: correspondences 0.5, 0.25, 0.1 m) of each scan to the voxelised map before it.
void open3d_job(benchmark::State& state) {
  omp_set_num_threads(int(state.range(0)));
  const double voxel = double(state.range(1)) / 1000;
  const int iterations = int(state.range(2));
  namespace reg = open3d::pipelines::registration;
  std::vector<open3d::geometry::PointCloud> full;
  for (const auto& s : job().scans) full.push_back(bench::to_open3d(s));
  std::vector<Eigen::Isometry3d> estimate;
  for (auto _ : state) {
    estimate.assign(1, job().odometry[0]);
    auto map = full[0].VoxelDownSample(voxel);
    map->Transform(job().odometry[0].matrix());
    for (std::size_t i = 1; i < full.size(); ++i) {
      const auto source = full[i].VoxelDownSample(voxel);
      Eigen::Matrix4d guess = job().odometry[i].matrix();
      for (const double distance : {0.5, 0.25, 0.1})
        guess = reg::RegistrationICP(*source, *map, distance, guess, reg::TransformationEstimationPointToPlane(),
                                     reg::ICPConvergenceCriteria(1e-6, 1e-6, iterations))
                    .transformation_;
      Eigen::Isometry3d pose;
      pose.matrix() = guess;
      estimate.push_back(pose);
      auto placed = *source;
      placed.Transform(guess);
      *map += placed;
      map = map->VoxelDownSample(voxel);
    }
  }
  report(state, estimate);
}
BENCHMARK(open3d_job)->ArgsProduct({{2}, {50, 100}, {10, 30}})->ArgNames({"threads", "voxel_mm", "icp_it"})->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

}  // namespace

BENCHMARK_MAIN();
