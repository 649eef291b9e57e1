// Interpretation kernels (Blodow et al. V-A, V-B) on a registered map, beside the same jobs
// through the peers' own functions:
//   planes:   semap-planes' algorithm (normals in the map, main axes, slabs, parts, labels)
//             against PCL's SACSegmentation (SACMODEL_PERPENDICULAR_PLANE along the same three
//             axes, the authors' 2.5 cm / 0.025 rad / 1000 iterations, repeated while 500 inliers
//             remain) with EuclideanClusterExtraction (10 cm, 500 points), and Open3D's
//             segment_plane repeated the same way (no axes: Open3D has no constrained plane);
//   fixtures: semap-fixtures against PCL's ExtractPolygonalPrismData (2.5-10 cm in front of the
//             same front hulls), EuclideanClusterExtraction (5 cm, 5 points) and a RANSAC line
//             (SACMODEL_LINE) per cluster;
//   colour regions: semap's median/MAD region growing over PCL's colour region-growing scene
//             against pcl::RegionGrowingRGB with its tutorial's parameters.
// Inputs: SEMAP_BENCH_MAP (a registered map with normals and colour) and
// SEMAP_BENCH_COLOUR_SCENE (region_growing_rgb_tutorial.pcd); see run_interpretation.py.
#include <benchmark/benchmark.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/segmentation/region_growing_rgb.h>
#include <pcl/segmentation/sac_segmentation.h>

#ifdef SEMAP_HAVE_OPEN3D
#include <open3d/geometry/PointCloud.h>

#include "peers/open3d_cloud.hpp"
#endif

#include <cstdlib>

#include "fixtures.hpp"
#include "fronts.hpp"
#include "planes.hpp"
#include "preprocess.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/threads.hpp"

namespace {

using namespace semap;

const char* env_path(const char* name) {
  const char* value = std::getenv(name);
  if (!value) throw std::runtime_error(std::string("set ") + name + " (see benchmarks/run_interpretation.py)");
  return value;
}

// The map as semap-planes sees it: normals estimated again in the map (8 cm, line-like
// neighbourhoods without), oriented as the scans saw them.
const PointCloud& map() {
  static const PointCloud cloud = [] {
    PointCloud c = read_pcd(env_path("SEMAP_BENCH_MAP"));
    const auto given = c.normals;
    preprocess::estimate_normals(c, preprocess::NormalSearch::Radius, 0, 0.08, 0.05);
    for (std::size_t i = 0; i < given.size(); ++i)
      if (given[i].allFinite() && c.normals[i].allFinite() && given[i].dot(c.normals[i]) < 0) c.normals[i] = -c.normals[i];
    return c;
  }();
  return cloud;
}
const planes::PlaneSet& map_planes() {
  static const planes::PlaneSet set = [] {
    planes::Report r;
    return planes::find_planes(map(), planes::Params{}, 0, r);
  }();
  return set;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const PointCloud& cloud) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : cloud.points) out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return out;
}

void semap_normals(benchmark::State& state) {
  ThreadLimit limit(int(state.range(0)));
  PointCloud c = read_pcd(env_path("SEMAP_BENCH_MAP"));
  for (auto _ : state) preprocess::estimate_normals(c, preprocess::NormalSearch::Radius, 0, 0.08, 0.05);
  state.counters["points"] = double(c.size());
}

void semap_planes(benchmark::State& state) {
  ThreadLimit limit(int(state.range(0)));
  map_planes();  // loaded outside the timing
  std::size_t found = 0;
  for (auto _ : state) {
    planes::Report r;
    found = planes::find_planes(map(), planes::Params{}, 0, r).planes.size();
  }
  state.counters["planes"] = double(found);
}

void pcl_planes(benchmark::State& state) {
  const auto cloud = to_pcl(map());
  const Eigen::Matrix3d axes = map_planes().axes;
  std::size_t found = 0;
  for (auto _ : state) {
    found = 0;
    pcl::PointIndices::Ptr remaining(new pcl::PointIndices);
    for (std::size_t i = 0; i < cloud->size(); ++i) remaining->indices.push_back(int(i));
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(cloud);
    for (int k = 0; k < 3; ++k) {
      for (int round = 0; round < 40; ++round) {
        pcl::SACSegmentation<pcl::PointXYZ> seg;
        seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
        seg.setMethodType(pcl::SAC_RANSAC);
        seg.setAxis(axes.col(k).cast<float>());
        seg.setEpsAngle(0.025);
        seg.setDistanceThreshold(0.025);
        seg.setMaxIterations(1000);
        seg.setOptimizeCoefficients(true);
        seg.setInputCloud(cloud);
        seg.setIndices(remaining);
        pcl::PointIndices inliers;
        pcl::ModelCoefficients coefficients;
        seg.segment(inliers, coefficients);
        if (inliers.indices.size() < 500) break;
        pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
        ec.setClusterTolerance(0.10);
        ec.setMinClusterSize(500);
        ec.setSearchMethod(tree);
        ec.setInputCloud(cloud);
        ec.setIndices(std::make_shared<pcl::PointIndices>(inliers));
        std::vector<pcl::PointIndices> parts;
        ec.extract(parts);
        found += parts.size();
        std::vector<int> rest;
        std::sort(inliers.indices.begin(), inliers.indices.end());
        std::set_difference(remaining->indices.begin(), remaining->indices.end(), inliers.indices.begin(), inliers.indices.end(),
                            std::back_inserter(rest));
        remaining->indices.swap(rest);
      }
    }
  }
  state.counters["planes"] = double(found);
}

#ifdef SEMAP_HAVE_OPEN3D
void open3d_planes(benchmark::State& state) {
  const auto full = bench::to_open3d(map());
  std::size_t found = 0;
  for (auto _ : state) {
    found = 0;
    auto rest = std::make_shared<open3d::geometry::PointCloud>(full);
    for (int round = 0; round < 40 && rest->points_.size() >= 500; ++round) {
      const auto [plane, inliers] = rest->SegmentPlane(0.025, 3, 1000);
      if (inliers.size() < 500) break;
      const auto part = rest->SelectByIndex(inliers);
      const auto labels = part->ClusterDBSCAN(0.10, 10);
      int clusters = 0;
      for (int l : labels) clusters = std::max(clusters, l + 1);
      found += std::size_t(clusters);
      rest = rest->SelectByIndex(inliers, true);
    }
  }
  state.counters["planes"] = double(found);
}
BENCHMARK(open3d_planes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
#endif

void semap_fixtures(benchmark::State& state) {
  ThreadLimit limit(int(state.range(0)));
  map_planes();
  std::size_t handles = 0, knobs = 0;
  for (auto _ : state) {
    fixtures::Report r;
    const auto set = fixtures::find_fixtures(map(), map_planes(), fixtures::Params{}, 0, r);
    handles = set.handles.size(), knobs = set.knobs.size();
  }
  state.counters["handles"] = double(handles);
  state.counters["knobs"] = double(knobs);
}

void pcl_fixtures(benchmark::State& state) {
  const auto cloud = to_pcl(map());
  const auto& set = map_planes();
  std::size_t lines = 0;
  for (auto _ : state) {
    lines = 0;
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(cloud);
    for (const auto& plane : set.planes) {
      if (plane.label != planes::Label::Front) continue;
      const PlaneFrame frame = plane.frame(set.up());
      auto hull = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      for (const auto& q : plane.hull) {
        const Eigen::Vector3d w = frame.from_plane(q);
        hull->push_back(pcl::PointXYZ(float(w.x()), float(w.y()), float(w.z())));
      }
      pcl::ExtractPolygonalPrismData<pcl::PointXYZ> prism;
      prism.setInputCloud(cloud);
      prism.setInputPlanarHull(hull);
      // PCL measures the height along the hull's plane normal, whose sign it picks itself:
      // both sides, as the paper's code did with its viewpoint check left out.
      prism.setHeightLimits(-0.10, 0.10);
      pcl::PointIndices inside;
      prism.segment(inside);
      pcl::PointIndices::Ptr in_front(new pcl::PointIndices);
      for (int i : inside.indices) {
        const double d = frame.distance(Eigen::Vector3d(cloud->at(i).x, cloud->at(i).y, cloud->at(i).z));
        if (d >= 0.025 && d <= 0.10) in_front->indices.push_back(i);
      }
      pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
      ec.setClusterTolerance(0.05);
      ec.setMinClusterSize(5);
      ec.setSearchMethod(tree);
      ec.setInputCloud(cloud);
      ec.setIndices(in_front);
      std::vector<pcl::PointIndices> clusters;
      ec.extract(clusters);
      for (auto& c : clusters) {
        pcl::SACSegmentation<pcl::PointXYZ> seg;
        seg.setModelType(pcl::SACMODEL_LINE);
        seg.setMethodType(pcl::SAC_RANSAC);
        seg.setDistanceThreshold(0.02);
        seg.setMaxIterations(200);
        seg.setInputCloud(cloud);
        seg.setIndices(std::make_shared<pcl::PointIndices>(c));
        pcl::PointIndices inliers;
        pcl::ModelCoefficients coefficients;
        seg.segment(inliers, coefficients);
        lines += inliers.indices.size() >= 0.7 * c.indices.size();
      }
    }
  }
  state.counters["lines"] = double(lines);
}

void semap_fronts(benchmark::State& state) {
  ThreadLimit limit(int(state.range(0)));
  fixtures::Report fr;
  const auto fixtures = fixtures::find_fixtures(map(), map_planes(), fixtures::Params{}, 0, fr);
  std::size_t found = 0;
  for (auto _ : state) {
    fronts::Report r;
    found = fronts::find_fronts(map(), map_planes(), fixtures, fronts::Params{}, r).size();
  }
  state.counters["hypotheses"] = double(found);
}

const PointCloud& colour_scene() {
  static const PointCloud cloud = read_pcd(env_path("SEMAP_BENCH_COLOUR_SCENE"));
  return cloud;
}

void semap_colour_regions(benchmark::State& state) {
  ThreadLimit limit(int(state.range(0)));
  colour_scene();
  fronts::Params params;
  params.grow_radius = 0.01;
  params.seed_radius = 0.005;
  std::size_t regions = 0;
  for (auto _ : state) fronts::colour_regions(colour_scene(), params, 100, regions);
  state.counters["regions"] = double(regions);
}

void pcl_region_growing_rgb(benchmark::State& state) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  for (std::size_t i = 0; i < colour_scene().size(); ++i) {
    const auto& p = colour_scene().points[i];
    if (!p.allFinite()) continue;
    pcl::PointXYZRGB q(std::uint8_t(colour_scene().rgb[i] >> 16), std::uint8_t(colour_scene().rgb[i] >> 8), std::uint8_t(colour_scene().rgb[i]));
    q.x = p.x(), q.y = p.y(), q.z = p.z();
    cloud->push_back(q);
  }
  std::size_t regions = 0;
  for (auto _ : state) {
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZRGB>>();
    pcl::RegionGrowingRGB<pcl::PointXYZRGB> reg;  // the tutorial's parameters
    reg.setInputCloud(cloud);
    reg.setSearchMethod(tree);
    reg.setDistanceThreshold(10);
    reg.setPointColorThreshold(6);
    reg.setRegionColorThreshold(5);
    reg.setMinClusterSize(600);
    std::vector<pcl::PointIndices> clusters;
    reg.extract(clusters);
    regions = clusters.size();
  }
  state.counters["regions"] = double(regions);
}

}  // namespace

BENCHMARK(semap_normals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(semap_planes)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(pcl_planes)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(semap_fixtures)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(pcl_fixtures)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(semap_fronts)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(semap_colour_regions)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(pcl_region_growing_rgb)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_MAIN();
