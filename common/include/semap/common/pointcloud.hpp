#pragma once
// The in-memory point cloud every stage shares: structure of arrays, optional attributes
// empty when absent. Kept free of PCL so that widely included code compiles fast.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

namespace semap {

struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint32_t> rgb;         // 0x00RRGGBB per point, or empty
  std::vector<Eigen::Vector3f> normals;   // unit normals per point, or empty
  std::vector<float> curvature;           // lambda0 / (lambda0 + lambda1 + lambda2), or empty
  std::vector<std::uint32_t> labels;      // per-point label, or empty
  std::vector<std::uint32_t> flags;       // per-point bits (kFlagColourSeen, ...), or empty
  std::vector<std::uint32_t> counts;      // sampled clouds: the measured points each point's voxel held, or empty
  std::uint32_t width = 0;                // organized clouds: width x height; else size x 1
  std::uint32_t height = 1;
  Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();
  Eigen::Quaternionf sensor_orientation = Eigen::Quaternionf::Identity();

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_rgb() const { return !rgb.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_labels() const { return !labels.empty(); }

  // Keeps the points whose index is in `keep`, in its order, with all their attributes; the
  // result is unorganized.
  PointCloud subset(const std::vector<std::size_t>& keep) const;
  // Throws InternalError if an attribute array's length differs from the point count.
  void check_consistent() const;
  // Appends the points of `other` with their attributes (both must carry the same ones).
  void append(const PointCloud& other);
};

// The measured points a cloud's point stands for: its voxel's count in a sampled cloud (see
// VoxelSampler), else 1.
inline double measured_points(const PointCloud& cloud, std::size_t i) {
  return cloud.counts.empty() ? 1.0 : double(std::max<std::uint32_t>(cloud.counts[i], 1));
}

// A voxel's key: 21 bits per axis, a million voxels either way of the origin (1 km at 1 mm).
std::uint64_t voxel_key(const Eigen::Vector3f& point, double voxel);

// One point per voxel, the first to arrive, with all its attributes: the kept points are
// measured ones (normals stay valid), and the size is bounded by the surface area, not the
// number of clouds. Each kept
// point counts the points its voxel received (`counts`), so that densities weighted by them are
// the measured cloud's: a voxel a single stray point reached weighs one, not as much as a
// voxel on the surface.
//
// `Keep::Mean` puts the voxel's point at the mean of the points it received (weighted by their
// counts) when the cloud is taken, its other attributes the first point's: the several sweeps
// and poses that saw a surface average its range noise, which a single measurement keeps whole.
class VoxelSampler {
 public:
  enum class Keep { First, Mean };
  explicit VoxelSampler(double voxel, Keep keep = Keep::First);
  ~VoxelSampler();
  void add(const PointCloud& cloud);  // non-finite points are skipped
  const PointCloud& cloud() const { return cloud_; }  // Keep::First only: Mean's points move at take()
  PointCloud take();  // the sampled cloud; the sampler starts empty again

 private:
  double voxel_;
  Keep keep_;
  std::vector<Eigen::Vector3d> sums_;  // Mean: per kept point, the count-weighted sum of its voxel's points
  struct Occupied;
  std::unique_ptr<Occupied> occupied_;
  PointCloud cloud_;
};

// The cloud sampled to one point per voxel (the first in order); voxel <= 0 returns it unchanged.
PointCloud voxel_sample(const PointCloud& cloud, double voxel);

// flags bit 0: some image saw the point, so its rgb is a measurement (not a placeholder).
inline constexpr std::uint32_t kFlagColourSeen = 1u;
// flags bits 8-15: the sweep of its scan pose the point came from (registration's local step).
inline constexpr int kFlagSweepShift = 8;
inline constexpr std::uint32_t kFlagSweepMask = 0xFFu << kFlagSweepShift;
inline std::uint32_t sweep_of(std::uint32_t flags) { return (flags & kFlagSweepMask) >> kFlagSweepShift; }

inline std::uint32_t pack_rgb(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  return (std::uint32_t(r) << 16) | (std::uint32_t(g) << 8) | std::uint32_t(b);
}

// A packed colour's grey level, 0 to 255 (ITU-R 601 luma weights).
inline double grey_level(std::uint32_t rgb) {
  return 0.299 * ((rgb >> 16) & 255) + 0.587 * ((rgb >> 8) & 255) + 0.114 * (rgb & 255);
}

}  // namespace semap
