// The octree's insertion (semap-octree's kernel) on one default-kitchen scan pose (4 sweeps,
// about 121 000 points) at 5 cm: semap's parallel ray casting beside OctoMap's own
// insertPointCloud, and the agreement of their voxel states. SEMAP_RUN: the run folder
// (default runs/quickstart). `bench_octree --compare A.ot B.ot` prints the agreement of two
// octree files as JSON (run_octree.py compares the stage's two methods with it).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "occupancy.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/raw_scan.hpp"

namespace {

using namespace semap;

const std::vector<octree::SweepRays>& first_scan() {
  static const std::vector<octree::SweepRays> sweeps = [] {
    const char* env = std::getenv("SEMAP_RUN");
    const std::filesystem::path run = env ? env : "runs/quickstart";
    const auto poses = H5File::open_read(run / "registration/poses.h5").read<double>("/map_from_scan").data;
    const Eigen::Isometry3d map_from_scan = rigid_from_row_major({poses.begin(), poses.begin() + 16}, "poses");
    const RawScan raw = read_raw_scan(run / "kitchen-default/scans/scan_000.h5");
    std::vector<octree::SweepRays> out;
    for (const auto& s : raw.sweeps) {
      octree::SweepRays r;
      const Eigen::Isometry3d m = map_from_scan * s.base_from_sweep;
      r.origin = m * s.sensor_origin.cast<double>();
      for (const auto& p : s.points) r.points.push_back((m * p.cast<double>()).cast<float>());
      out.push_back(std::move(r));
    }
    return out;
  }();
  return sweeps;
}

void semap_insert(benchmark::State& state) {
  for (auto _ : state) {
    octomap::OcTree tree(0.05);
    octree::insert_scans(tree, {first_scan()});
    benchmark::DoNotOptimize(tree.size());
  }
}

void octomap_insert(benchmark::State& state) {
  for (auto _ : state) {
    octomap::OcTree tree(0.05);
    octree::insert_scan_octomap(tree, first_scan());
    benchmark::DoNotOptimize(tree.size());
  }
}

void fringe(benchmark::State& state) {
  octomap::OcTree tree(0.05);
  octree::insert_scans(tree, {first_scan()});
  for (auto _ : state) benchmark::DoNotOptimize(octree::fringe_voxels(tree, octree::FringeParams{}));
}

BENCHMARK(semap_insert)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(octomap_insert)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(fringe)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--compare") {
    auto load = [](const char* path) {
      try {
        return semap::octree::read_octree(path);
      } catch (const std::exception& e) {
        std::cerr << e.what() << "\n";
        std::exit(2);
      }
    };
    const auto a = load(argv[2]), b = load(argv[3]);
    const auto agreement = semap::octree::compare_trees(*a, *b);
    std::cout << "{\"compared\": " << agreement.compared << ", \"differing\": " << agreement.differing << "}\n";
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
