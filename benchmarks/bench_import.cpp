// semap-import kernels beside the peers:
//   bag:  a bag of the default kitchen's scan poses (the simulator's, PR2 topics) into raw scans,
//         from the PointCloud2 sweeps and from the LaserScan lines (run_import.py times ROS's
//         own Python reader deserialising the same messages);
//   pcd:  semap's PCD reader against PCL's pcl::io::loadPCDFile on the same real files;
//   ndt:  PCL's NDT tutorial on its two room scans (its parameters: 0.2 m approximate voxel grid
//         on the source, epsilon 0.01, step 0.1, resolution 1.0, 35 iterations, the tutorial's
//         guess): the result run_import.py puts beside semap's registration of the same scans.
// Inputs: SEMAP_BENCH_BAG, SEMAP_BENCH_ROOM_SCANS (folder with room_scan1.pcd, room_scan2.pcd),
//         SEMAP_BENCH_ORGANIZED (an organized PCD); see run_import.py.
#include <benchmark/benchmark.h>
#include <pcl/filters/approximate_voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>

#include <cstdlib>
#include <filesystem>

#include "bag_import.hpp"
#include "semap/common/pcd_io.hpp"

namespace {

using namespace semap;

std::filesystem::path env_path(const char* name) {
  const char* value = std::getenv(name);
  if (!value) throw std::runtime_error(std::string("set ") + name + " (see benchmarks/run_import.py)");
  return value;
}

void semap_import_bag(benchmark::State& state) {
  bag::BagImportOptions options;
  options.points = state.range(0) == 0 ? bag::PointSource::Clouds : bag::PointSource::LaserScans;
  std::size_t points = 0, scans = 0;
  for (auto _ : state) {
    const auto imported = bag::import_bag(env_path("SEMAP_BENCH_BAG"), options);
    scans = imported.size();
    points = 0;
    for (const auto& s : imported) points += s.point_count();
  }
  state.counters["scans"] = double(scans);
  state.counters["points"] = double(points);
}
BENCHMARK(semap_import_bag)->Arg(0)->Arg(1)->ArgName("laser_scans")->Unit(benchmark::kMillisecond)->UseRealTime();

std::filesystem::path pcd_file(int which) {
  return which == 0 ? env_path("SEMAP_BENCH_ROOM_SCANS") / "room_scan1.pcd" : env_path("SEMAP_BENCH_ORGANIZED");
}

void semap_read_pcd(benchmark::State& state) {
  std::size_t points = 0;
  for (auto _ : state) points = read_pcd(pcd_file(int(state.range(0)))).size();
  state.counters["points"] = double(points);
}
BENCHMARK(semap_read_pcd)->Arg(0)->Arg(1)->ArgName("organized")->Unit(benchmark::kMillisecond)->UseRealTime();

void pcl_load_pcd(benchmark::State& state) {
  std::size_t points = 0;
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    if (pcl::io::loadPCDFile(pcd_file(int(state.range(0))).string(), cloud) != 0) throw std::runtime_error("PCL cannot read the file");
    points = cloud.size();
  }
  state.counters["points"] = double(points);
}
BENCHMARK(pcl_load_pcd)->Arg(0)->Arg(1)->ArgName("organized")->Unit(benchmark::kMillisecond)->UseRealTime();

void pcl_ndt_tutorial(benchmark::State& state) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr target(new pcl::PointCloud<pcl::PointXYZ>), input(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::io::loadPCDFile((env_path("SEMAP_BENCH_ROOM_SCANS") / "room_scan1.pcd").string(), *target);
  pcl::io::loadPCDFile((env_path("SEMAP_BENCH_ROOM_SCANS") / "room_scan2.pcd").string(), *input);
  Eigen::Matrix4f result = Eigen::Matrix4f::Identity();
  double fitness = 0;
  bool converged = false;
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr filtered(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::ApproximateVoxelGrid<pcl::PointXYZ> grid;
    grid.setLeafSize(0.2f, 0.2f, 0.2f);
    grid.setInputCloud(input);
    grid.filter(*filtered);
    pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
    ndt.setTransformationEpsilon(0.01);
    ndt.setStepSize(0.1);
    ndt.setResolution(1.0f);
    ndt.setMaximumIterations(35);
    ndt.setInputSource(filtered);
    ndt.setInputTarget(target);
    const Eigen::Matrix4f guess = (Eigen::Translation3f(1.79387f, 0.720047f, 0.0f) * Eigen::AngleAxisf(0.6931f, Eigen::Vector3f::UnitZ())).matrix();
    pcl::PointCloud<pcl::PointXYZ> aligned;
    ndt.align(aligned, guess);
    result = ndt.getFinalTransformation();
    fitness = ndt.getFitnessScore();
    converged = ndt.hasConverged();
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) state.counters["m" + std::to_string(r) + std::to_string(c)] = double(result(r, c));
  state.counters["fitness_score"] = fitness;
  state.counters["converged"] = converged;
}
BENCHMARK(pcl_ndt_tutorial)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
