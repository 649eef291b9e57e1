#include "preprocess.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "semap/common/error.hpp"
#include "semap/common/kdtree.hpp"
#include "semap/common/progress.hpp"

namespace semap::preprocess {

NormalSearch parse_normal_search(const std::string& name) {
  if (name == "knn") return NormalSearch::Knn;
  if (name == "radius") return NormalSearch::Radius;
  throw InternalError("unknown normal search " + name);
}

std::vector<std::size_t> finite_indices(const PointCloud& cloud) {
  std::vector<std::size_t> keep;
  keep.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.points[i].allFinite()) keep.push_back(i);
  return keep;
}

PointCloud voxel_grid(const PointCloud& cloud, double leaf_size) {
  if (!(leaf_size > 0)) throw InternalError("voxel size must be positive");
  struct Entry {
    std::int64_t x, y, z;
    std::size_t index;
    bool operator<(const Entry& o) const { return std::tie(x, y, z, index) < std::tie(o.x, o.y, o.z, o.index); }
    bool same_voxel(const Entry& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  std::vector<Entry> entries(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>() / leaf_size;
    entries[i] = {std::int64_t(std::floor(p.x())), std::int64_t(std::floor(p.y())), std::int64_t(std::floor(p.z())), i};
  }
  std::sort(entries.begin(), entries.end());
  PointCloud out;
  out.sensor_origin = cloud.sensor_origin;
  out.sensor_orientation = cloud.sensor_orientation;
  for (std::size_t begin = 0; begin < entries.size();) {
    std::size_t end = begin;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double r = 0, g = 0, b = 0;
    while (end < entries.size() && entries[end].same_voxel(entries[begin])) {
      const std::size_t i = entries[end].index;
      sum += cloud.points[i].cast<double>();
      if (cloud.has_rgb()) {
        r += (cloud.rgb[i] >> 16) & 255;
        g += (cloud.rgb[i] >> 8) & 255;
        b += cloud.rgb[i] & 255;
      }
      ++end;
    }
    const double n = double(end - begin);
    out.points.push_back((sum / n).cast<float>());
    if (cloud.has_rgb())
      out.rgb.push_back(pack_rgb(std::uint8_t(std::lround(r / n)), std::uint8_t(std::lround(g / n)), std::uint8_t(std::lround(b / n))));
    // Label and flags of the voxel's first point: they name a thing, they do not average.
    if (cloud.has_labels()) out.labels.push_back(cloud.labels[entries[begin].index]);
    if (!cloud.flags.empty()) out.flags.push_back(cloud.flags[entries[begin].index]);
    begin = end;
  }
  out.width = std::uint32_t(out.points.size());
  return out;
}

OutlierResult statistical_outliers(const PointCloud& cloud, int mean_k, double stddev_mul) {
  OutlierResult result;
  const std::size_t n = cloud.size();
  result.mean_distance.assign(n, 0.f);
  if (n < 2) {
    for (std::size_t i = 0; i < n; ++i) result.kept.push_back(i);
    return result;
  }
  const KdTree tree(cloud.points);
  const std::size_t k = std::min<std::size_t>(std::size_t(mean_k) + 1, n);  // +1: the point itself
  Progress progress("outlier removal", n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::uint32_t> indices;
    std::vector<float> distances;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t found = tree.knn(cloud.points[i], k, indices, distances);
      double sum = 0;
      for (std::size_t j = 1; j < found; ++j) sum += std::sqrt(double(distances[j]));
      result.mean_distance[i] = float(found > 1 ? sum / double(found - 1) : 0.0);
    }
    progress.advance(range.size());
  });
  // Serial sums in index order: the threshold is the same for any thread count.
  double sum = 0, sum_sq = 0;
  for (float d : result.mean_distance) {
    sum += d;
    sum_sq += double(d) * d;
  }
  const double mean = sum / double(n);
  const double variance = std::max(0.0, (sum_sq - sum * sum / double(n)) / double(n - 1));
  result.threshold = mean + stddev_mul * std::sqrt(variance);
  for (std::size_t i = 0; i < n; ++i)
    if (result.mean_distance[i] <= result.threshold) result.kept.push_back(i);
  return result;
}

void estimate_normals(PointCloud& cloud, NormalSearch search, int k, double radius, double min_spread) {
  const std::size_t n = cloud.size();
  cloud.normals.assign(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  cloud.curvature.assign(n, std::numeric_limits<float>::quiet_NaN());
  if (n < 3) return;
  const KdTree tree(cloud.points);
  const Eigen::Vector3f viewpoint = cloud.sensor_origin;
  Progress progress("normals", n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::uint32_t> indices;
    std::vector<float> distances;
    std::vector<std::pair<std::uint32_t, float>> matches;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      if (search == NormalSearch::Knn) {
        tree.knn(cloud.points[i], std::size_t(k), indices, distances);
      } else {
        tree.radius(cloud.points[i], float(radius), matches);
        indices.clear();
        for (const auto& m : matches) indices.push_back(m.first);
      }
      if (indices.size() < 3) continue;
      // Centred in double: float covariance loses the smallest eigenvalue far from the origin.
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (auto j : indices) centroid += cloud.points[j].cast<double>();
      centroid /= double(indices.size());
      Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
      for (auto j : indices) {
        const Eigen::Vector3d d = cloud.points[j].cast<double>() - centroid;
        covariance.noalias() += d * d.transpose();
      }
      covariance /= double(indices.size());
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
      const Eigen::Vector3d eigenvalues = solver.eigenvalues();  // ascending
      if (eigenvalues[1] < min_spread * eigenvalues[2]) continue;  // neighbours along a line: no surface normal
      Eigen::Vector3f normal = solver.eigenvectors().col(0).cast<float>();
      if (normal.dot(viewpoint - cloud.points[i]) < 0) normal = -normal;
      const double total = eigenvalues.sum();
      cloud.normals[i] = normal;
      cloud.curvature[i] = float(total > 0 ? std::max(0.0, eigenvalues[0]) / total : 0.0);
    }
    progress.advance(range.size());
  });
}

std::vector<std::size_t> unveiled_indices(const PointCloud& scan, double min_angle_deg) {
  const double sin_min = std::sin(min_angle_deg * M_PI / 180), cos_neighbour = std::cos(M_PI / 180);
  const Eigen::Vector3f origin = scan.sensor_origin;
  const bool sweeps = scan.flags.size() == scan.size();
  auto finite = [&](std::size_t i) { return scan.points[i].allFinite(); };
  // Whether i lies behind its neighbour j along i's beam: the segment from j to i runs along the
  // beam, away from the sensor. A near edge's last point lies before its neighbour and is a true
  // point of its surface; a mixed return lies behind the edge, and so does the far surface's first.
  auto behind_along_beam = [&](std::size_t i, std::size_t j) {
    if (!finite(j) || (sweeps && sweep_of(scan.flags[i]) != sweep_of(scan.flags[j]))) return false;
    const Eigen::Vector3f beam = (scan.points[i] - origin).normalized(), other = (scan.points[j] - origin).normalized();
    if (beam.dot(other) < cos_neighbour) return false;  // another line, or a gap of many beams
    const Eigen::Vector3f segment = scan.points[j] - scan.points[i];
    const float length = segment.norm();
    return length > 0 && segment.dot(beam) < 0 && beam.cross(segment).norm() < sin_min * length;
  };
  std::vector<std::size_t> kept;
  kept.reserve(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!finite(i)) continue;
    const bool veils = (i > 0 && behind_along_beam(i, i - 1)) || (i + 1 < scan.size() && behind_along_beam(i, i + 1));
    if (!veils) kept.push_back(i);
  }
  return kept;
}

PointCloud run(const PointCloud& input, const Params& params, Report& report) {
  report = Report{};
  report.input_points = input.size();
  const auto finite = finite_indices(input);
  report.non_finite = input.size() - finite.size();
  PointCloud cloud = input.subset(finite);
  if (params.veiling_min_angle_deg > 0) {
    const auto unveiled = unveiled_indices(input, params.veiling_min_angle_deg);
    report.veiling = finite.size() - unveiled.size();
    cloud = input.subset(unveiled);
  }
  if (params.voxel_size > 0) cloud = voxel_grid(cloud, params.voxel_size);
  report.after_voxel = cloud.size();
  if (params.remove_outliers) {
    const auto outliers = statistical_outliers(cloud, params.outlier_mean_k, params.outlier_stddev_mul);
    report.outliers = cloud.size() - outliers.kept.size();
    report.outlier_threshold = outliers.threshold;
    cloud = cloud.subset(outliers.kept);
  }
  estimate_normals(cloud, params.normal_search, params.normal_k, params.normal_radius);
  std::vector<std::size_t> with_normal;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (std::isfinite(cloud.curvature[i])) with_normal.push_back(i);
  report.without_normal = cloud.size() - with_normal.size();
  if (params.drop_without_normal && report.without_normal > 0) cloud = cloud.subset(with_normal);
  report.output_points = cloud.size();
  return cloud;
}

}  // namespace semap::preprocess
