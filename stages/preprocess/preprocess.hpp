#pragma once
// Blodow et al. IV-A preprocessing: drop non-finite points, optional voxel grid, statistical
// outlier removal, normals and curvature by local PCA. Pure algorithms on PointCloud (no I/O).
// Every point is processed independently, so results do not depend on the thread count.
#include <cstddef>
#include <string>
#include <vector>

#include "semap/common/pointcloud.hpp"

namespace semap::preprocess {

enum class NormalSearch { Knn, Radius };

struct Params {
  // Veiling points (a range between the two surfaces a beam straddled at a depth edge): a point
  // whose segment to the next return of its line runs within this angle of its own beam is
  // dropped, before anything else (the classic scan-shadow test); 0 = off.
  double veiling_min_angle_deg = 0.0;
  double voxel_size = 0.0;           // m; 0 = no voxel grid
  bool remove_outliers = true;
  int outlier_mean_k = 20;           // neighbours for the mean distance
  double outlier_stddev_mul = 1.0;   // keep mean distance <= mu + mul * sigma
  NormalSearch normal_search = NormalSearch::Knn;
  int normal_k = 20;                 // neighbours (query point included), knn mode
  double normal_radius = 0.05;       // m, radius mode
  bool drop_without_normal = true;   // radius mode: points with < 3 neighbours
};

struct Report {
  std::size_t input_points = 0;
  std::size_t non_finite = 0;
  std::size_t veiling = 0;
  std::size_t after_voxel = 0;
  std::size_t outliers = 0;
  double outlier_threshold = 0;  // m, the mean-distance cut
  std::size_t without_normal = 0;
  std::size_t output_points = 0;
};

// Indices of the points of a scan in beam order (a line's returns one after another, sweeps by
// their flags) that do not veil an edge: the point does not lie behind a neighbouring return of
// the same line and sweep (its direction from the sensor within 1 degree) on a segment within
// `min_angle_deg` of the point's beam. Mixed returns between a near edge and the surface behind
// go, and the far surface's first point; the near edge's last point stays. The beams are taken
// from the cloud's sensor origin.
std::vector<std::size_t> unveiled_indices(const PointCloud& scan, double min_angle_deg);

// Indices of points whose coordinates are all finite.
std::vector<std::size_t> finite_indices(const PointCloud& cloud);

// Centroid (and mean colour) of the points in each occupied voxel, ordered by voxel key.
PointCloud voxel_grid(const PointCloud& cloud, double leaf_size);

struct OutlierResult {
  std::vector<std::size_t> kept;      // ascending
  std::vector<float> mean_distance;   // per input point, m
  double threshold = 0;
};
// PCL's StatisticalOutlierRemoval rule: mean distance to the k nearest others against the
// cloud-wide mean + mul * standard deviation of that distance.
OutlierResult statistical_outliers(const PointCloud& cloud, int mean_k, double stddev_mul);

// Fills cloud.normals and cloud.curvature; normals point towards cloud.sensor_origin.
// Points without enough neighbours (radius mode) get NaN normal and curvature, and so do
// points whose neighbours lie along a line (second eigenvalue under min_spread times the
// largest: one scan line of a sparse tilting scan), whose plane the PCA cannot know.
void estimate_normals(PointCloud& cloud, NormalSearch search, int k, double radius, double min_spread = 0.0);

// The whole stage algorithm.
PointCloud run(const PointCloud& input, const Params& params, Report& report);

NormalSearch parse_normal_search(const std::string& name);

}  // namespace semap::preprocess
