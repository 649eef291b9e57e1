#pragma once
// ROS 1 bags to raw scans: tilting-laser sweeps (assembled PointCloud2 clouds, or LaserScan
// lines assembled through the tilt joint's tf), colour images with their CameraInfo, and the
// base's pose from tf or an odometry / AMCL topic. Every problem with the bag is an InputError
// naming the bag and what is missing where.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "bag_layout.hpp"
#include "semap/common/raw_scan.hpp"

namespace semap::bag {

enum class PointSource { Clouds, LaserScans };

struct BagImportOptions {
  BagLayout layout;
  PointSource points = PointSource::Clouds;
  bool images = true;
  // Empty: the scan pose estimate is fixed_frame -> base_frame from tf. Else a topic of
  // nav_msgs/Odometry, geometry_msgs/PoseWithCovarianceStamped (AMCL) or PoseStamped.
  std::string pose_topic;
  double split_distance = 0.1;  // m the base moves between sweeps of different scan poses
  double sweep_gap = 1.0;       // s between LaserScan lines that ends a sweep
  double max_stamp_offset = 0.1;  // s between an image and its CameraInfo, or a pose message and a sweep
  bool projection_matrix = false;  // intrinsics from CameraInfo's P (rectified images) instead of K
  std::vector<std::pair<double, double>> windows;  // bag time: one scan pose each; empty: split by motion
};

std::vector<RawScan> import_bag(const std::filesystem::path& path, const BagImportOptions& options);

// Every record, length and offset of a ROS 1 bag checked against the file (InputError naming
// it): ROS's header parser reads past its buffer on a corrupt bag, so nothing reaches it unchecked.
void check_bag_structure(const std::filesystem::path& path);

// "t0:t1, t2:t3" (seconds of bag time) as windows; InputError naming `origin` otherwise.
std::vector<std::pair<double, double>> parse_windows(const std::string& text, const std::string& origin);

}  // namespace semap::bag
