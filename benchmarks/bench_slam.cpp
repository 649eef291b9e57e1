// Feature SLAM kernels (Trevor et al. III) on a real drive's base-laser scans, beside the peer:
//   lines: semap's wall lines (RANSAC on nearby pairs, runs split at gaps) over every scan of
//          the drive, against PCL's SACSegmentation with SACMODEL_LINE (the same 3 cm and 150
//          iterations, repeated while 25 inliers remain; PCL has no run splitting);
//   graph: the association and the factor graph over the whole drive, from the lines.
// Input: SEMAP_BENCH_PATH (a dataset's path.h5); see run_slam.py.
#include <benchmark/benchmark.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <cstdlib>

#include "lines.hpp"
#include "semap/common/hdf5.hpp"
#include "slam.hpp"

namespace {

using namespace semap;

struct Drive {
  std::vector<std::vector<Eigen::Vector2d>> scans;
  std::vector<slam::Pose2d> odometry;
};

const Drive& drive() {
  static const Drive d = [] {
    const char* path = std::getenv("SEMAP_BENCH_PATH");
    if (!path) throw std::runtime_error("set SEMAP_BENCH_PATH (see benchmarks/run_slam.py)");
    const H5File file = H5File::open_read(path);
    const auto ranges = file.read<float>("/ranges");
    const auto odometry = file.read<double>("/odometry").data;
    const auto laser = file.read<double>("/laser_in_base").data;
    Drive out;
    const std::size_t beams = std::size_t(ranges.dim(1));
    for (std::size_t k = 0; k < ranges.dim(0); ++k) {
      out.scans.push_back(slam::scan_points(ranges.data.data() + k * beams, beams, file.real_attribute("/ranges", "angle_min_rad"),
                                            file.real_attribute("/ranges", "angle_increment_rad"), file.real_attribute("/ranges", "range_max_m"),
                                            {laser[0], laser[1]}));
      out.odometry.push_back({odometry[3 * k], odometry[3 * k + 1], odometry[3 * k + 2]});
    }
    return out;
  }();
  return d;
}

void semap_lines(benchmark::State& state) {
  std::size_t lines = 0;
  for (auto _ : state) {
    lines = 0;
    for (std::size_t k = 0; k < drive().scans.size(); ++k) lines += slam::extract_lines(drive().scans[k], slam::LineParams{}, k + 1).size();
  }
  state.counters["lines_per_scan"] = double(lines) / double(drive().scans.size());
}
BENCHMARK(semap_lines)->Unit(benchmark::kMillisecond)->UseRealTime();

void pcl_lines(benchmark::State& state) {
  std::size_t lines = 0;
  for (auto _ : state) {
    lines = 0;
    for (const auto& scan : drive().scans) {
      pcl::PointCloud<pcl::PointXYZ>::Ptr rest(new pcl::PointCloud<pcl::PointXYZ>);
      for (const auto& p : scan) rest->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), 0.f));
      pcl::SACSegmentation<pcl::PointXYZ> seg;
      seg.setModelType(pcl::SACMODEL_LINE);
      seg.setMethodType(pcl::SAC_RANSAC);
      seg.setDistanceThreshold(0.03);
      seg.setMaxIterations(150);
      for (int n = 0; n < 12 && rest->size() >= 25; ++n) {
        pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
        pcl::ModelCoefficients coefficients;
        seg.setInputCloud(rest);
        seg.segment(*inliers, coefficients);
        if (inliers->indices.size() < 25) break;
        ++lines;
        pcl::ExtractIndices<pcl::PointXYZ> extract;
        extract.setInputCloud(rest);
        extract.setIndices(inliers);
        extract.setNegative(true);
        pcl::PointCloud<pcl::PointXYZ>::Ptr next(new pcl::PointCloud<pcl::PointXYZ>);
        extract.filter(*next);
        rest = next;
      }
    }
  }
  state.counters["lines_per_scan"] = double(lines) / double(drive().scans.size());
}
BENCHMARK(pcl_lines)->Unit(benchmark::kMillisecond)->UseRealTime();

void semap_graph(benchmark::State& state) {
  std::vector<std::vector<slam::LineFeature>> features;
  for (std::size_t k = 0; k < drive().scans.size(); ++k) features.push_back(slam::extract_lines(drive().scans[k], slam::LineParams{}, k + 1));
  std::size_t landmarks = 0;
  for (auto _ : state) landmarks = slam::run_slam(drive().odometry, features, slam::SlamParams{}).landmarks.size();
  state.counters["landmarks"] = double(landmarks);
  state.counters["samples"] = double(features.size());
}
BENCHMARK(semap_graph)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
