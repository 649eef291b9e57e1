#include "semap/common/pointcloud.hpp"

#include <cmath>
#include <unordered_map>

#include "semap/common/error.hpp"

namespace semap {

PointCloud PointCloud::subset(const std::vector<std::size_t>& keep) const {
  PointCloud out;
  out.sensor_origin = sensor_origin;
  out.sensor_orientation = sensor_orientation;
  out.points.reserve(keep.size());
  for (std::size_t i : keep) out.points.push_back(points[i]);
  if (has_rgb()) for (std::size_t i : keep) out.rgb.push_back(rgb[i]);
  if (has_normals()) for (std::size_t i : keep) out.normals.push_back(normals[i]);
  if (!curvature.empty()) for (std::size_t i : keep) out.curvature.push_back(curvature[i]);
  if (has_labels()) for (std::size_t i : keep) out.labels.push_back(labels[i]);
  if (!flags.empty()) for (std::size_t i : keep) out.flags.push_back(flags[i]);
  if (!counts.empty()) for (std::size_t i : keep) out.counts.push_back(counts[i]);
  out.width = std::uint32_t(out.points.size());
  out.height = 1;
  return out;
}

void PointCloud::check_consistent() const {
  const std::size_t n = points.size();
  auto check = [&](std::size_t size, const char* what) {
    if (size != 0 && size != n)
      throw InternalError(std::string("point cloud has ") + std::to_string(size) + " " + what + " for " + std::to_string(n) + " points");
  };
  check(rgb.size(), "colours");
  check(normals.size(), "normals");
  check(curvature.size(), "curvatures");
  check(labels.size(), "labels");
  check(flags.size(), "flags");
  check(counts.size(), "counts");
}

void PointCloud::append(const PointCloud& other) {
  if (has_rgb() != other.has_rgb() || has_normals() != other.has_normals() || curvature.empty() != other.curvature.empty() ||
      has_labels() != other.has_labels() || flags.empty() != other.flags.empty() || counts.empty() != other.counts.empty())
    if (!empty() && !other.empty()) throw InternalError("appending a point cloud with other attributes");
  if (empty()) {
    const Eigen::Vector3f origin = sensor_origin;
    const Eigen::Quaternionf orientation = sensor_orientation;
    *this = other;
    sensor_origin = origin;
    sensor_orientation = orientation;
    return;
  }
  points.insert(points.end(), other.points.begin(), other.points.end());
  rgb.insert(rgb.end(), other.rgb.begin(), other.rgb.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  curvature.insert(curvature.end(), other.curvature.begin(), other.curvature.end());
  labels.insert(labels.end(), other.labels.begin(), other.labels.end());
  flags.insert(flags.end(), other.flags.begin(), other.flags.end());
  counts.insert(counts.end(), other.counts.begin(), other.counts.end());
  width = std::uint32_t(points.size());
  height = 1;
}

std::uint64_t voxel_key(const Eigen::Vector3f& point, double voxel) {
  std::uint64_t key = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const auto cell = std::int64_t(std::floor(double(point[axis]) / voxel)) & 0x1FFFFF;
    key = (key << 21) | std::uint64_t(cell);
  }
  return key;
}

struct VoxelSampler::Occupied {
  std::unordered_map<std::uint64_t, std::size_t> kept;  // voxel -> index of its point in cloud_
};

VoxelSampler::VoxelSampler(double voxel, Keep keep)
    : voxel_(voxel), keep_(keep), occupied_(std::make_unique<Occupied>()) {
  if (!(voxel > 0)) throw InternalError("voxel size must be positive");
}
VoxelSampler::~VoxelSampler() = default;

void VoxelSampler::add(const PointCloud& cloud) {
  const bool mean = keep_ == Keep::Mean;
  std::vector<std::size_t> keep;
  std::vector<std::uint32_t> kept_counts;
  std::vector<Eigen::Vector3d> kept_sums;
  const std::size_t base = cloud_.size();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) continue;
    const std::uint32_t weight = cloud.counts.empty() ? 1u : cloud.counts[i];
    const auto [at, inserted] = occupied_->kept.try_emplace(voxel_key(p, voxel_), base + keep.size());
    if (inserted) {
      keep.push_back(i);
      kept_counts.push_back(weight);
      if (mean) kept_sums.push_back(p.cast<double>() * weight);
    } else if (at->second >= base) {
      kept_counts[at->second - base] += weight;
      if (mean) kept_sums[at->second - base] += p.cast<double>() * weight;
    } else {
      cloud_.counts[at->second] += weight;
      if (mean) sums_[at->second] += p.cast<double>() * weight;
    }
  }
  PointCloud part = cloud.subset(keep);
  part.counts = std::move(kept_counts);
  cloud_.append(part);
  sums_.insert(sums_.end(), kept_sums.begin(), kept_sums.end());
}

PointCloud VoxelSampler::take() {
  occupied_->kept.clear();
  for (std::size_t i = 0; i < sums_.size(); ++i) cloud_.points[i] = (sums_[i] / double(cloud_.counts[i])).cast<float>();
  sums_.clear();
  PointCloud out = std::move(cloud_);
  cloud_ = PointCloud();
  return out;
}

PointCloud voxel_sample(const PointCloud& cloud, double voxel) {
  if (!(voxel > 0)) return cloud;
  VoxelSampler sampler(voxel);
  sampler.add(cloud);
  PointCloud out = sampler.take();
  out.sensor_origin = cloud.sensor_origin;
  out.sensor_orientation = cloud.sensor_orientation;
  return out;
}

}  // namespace semap
