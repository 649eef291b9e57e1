#include "pairwise.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <cmath>
#include <optional>

#include "semap/common/error.hpp"
#include "semap/common/kdtree.hpp"

namespace semap::register_scans {

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names{"planar_icp", "icp", "point_to_plane", "gicp"};
  return names;
}

Method parse_method(const std::string& name) {
  const auto& names = method_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return Method(i);
  throw InternalError("unknown registration method " + name);
}

const std::string& method_name(Method method) { return method_names().at(std::size_t(method)); }

std::vector<double> distance_schedule(const PlanarIcpParams& params) {
  std::vector<double> distances;
  for (double d = params.start_distance; d > params.overlap_radius * 1.0001; d *= 0.5) distances.push_back(d);
  distances.push_back(params.overlap_radius);
  return distances;
}

AlignmentQuality alignment_quality(const KdTree& tree, const PointCloud& source, const Eigen::Isometry3d& target_from_source,
                                   double distance) {
  AlignmentQuality quality;
  if (tree.size() == 0 || source.empty()) return quality;
  const Eigen::Isometry3f t = target_from_source.cast<float>();
  const float limit = float(distance * distance);
  struct Sums {
    std::size_t finite = 0, inliers = 0;
    double squared = 0;
  };
  // Deterministic reduce: the same chunks joined in the same order at any thread count.
  const Sums sums = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source.size(), 4096), Sums{},
      [&](const tbb::blocked_range<std::size_t>& range, Sums s) {
        std::vector<std::uint32_t> index;
        std::vector<float> squared;
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          if (!source.points[i].allFinite()) continue;
          ++s.finite;
          if (tree.knn(t * source.points[i], 1, index, squared) == 0 || squared[0] > limit) continue;
          ++s.inliers;
          s.squared += squared[0];
        }
        return s;
      },
      [](Sums a, const Sums& b) {
        a.finite += b.finite;
        a.inliers += b.inliers;
        a.squared += b.squared;
        return a;
      });
  if (sums.finite) quality.fitness = double(sums.inliers) / double(sums.finite);
  if (sums.inliers) quality.rmse = std::sqrt(sums.squared / double(sums.inliers));
  return quality;
}

PairResult align_pair(const PointCloud& target, const PointCloud& source, const Eigen::Isometry3d& initial,
                      const PairwiseParams& params, const KdTree* target_tree) {
  if (target.empty() || source.empty()) {
    PairResult none;
    none.target_from_source = initial;
    return none;
  }
  std::optional<KdTree> own_tree;
  if (!target_tree) own_tree.emplace(target.points);
  const KdTree& tree = target_tree ? *target_tree : *own_tree;
  PairResult result = params.method == Method::planar_icp ? planar_icp(target, source, initial, params.icp, &tree)
                                                          : pcl_align(params.method, target, source, initial, params.icp);
  const AlignmentQuality quality = alignment_quality(tree, source, result.target_from_source, params.icp.overlap_radius);
  result.fitness = quality.fitness;
  result.inlier_rmse = quality.rmse;
  result.converged = result.converged && quality.fitness >= params.min_fitness;
  return result;
}

}  // namespace semap::register_scans
