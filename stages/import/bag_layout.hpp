#pragma once
// How a ROS 1 bag of a tilting-laser robot is laid out: the topics and tf frames semap writes
// (as a PR2 publishes them) and reads by default. No ROS header here: the stages that include
// this stay free of the ROS build.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "semap/common/raw_scan.hpp"

namespace semap::bag {

struct BagLayout {
  std::string fixed_frame = "odom_combined";          // odometry's frame: the turns between sweeps
  std::string base_frame = "base_link";
  std::string laser_mount_frame = "laser_tilt_mount_link";  // the tilt centre: the sweep's sensor origin
  std::string laser_frame = "laser_tilt_link";        // the LaserScan's frame, tilted line by line
  std::string camera_frame = "high_def_optical_frame";  // optical: z forward, x right, y down
  std::string cloud_topic = "/tilt_scanner_cloud";    // sensor_msgs/PointCloud2, one assembled sweep each
  std::string scan_topic = "/tilt_scan";              // sensor_msgs/LaserScan, one tilt line each
  std::string odometry_topic = "/base_odometry/odom";  // nav_msgs/Odometry
  std::string image_topic = "/prosilica/image_rect_color/compressed";  // sensor_msgs/CompressedImage (png)
  std::string camera_info_topic = "/prosilica/camera_info";
};

// The tilting laser's fan, to write each tilt line as a sensor_msgs/LaserScan.
struct LaserFan {
  double angle_min = 0, angle_increment = 0;  // rad, in the laser frame (x forward, z up at tilt 0)
  int beams = 0;
  double range_min = 0, range_max = 0;  // m
  std::vector<double> tilt_rad;         // per line; positive raises the fan
  bool planar = true;                   // false: lines are cones (not LaserScans): none written
};

// Each point's tilt line, per scan and sweep, in the order of RawSweep::points.
using LinesOfPoints = std::vector<std::vector<std::vector<std::uint16_t>>>;

// Writes the scans as a bag: tf (fixed -> base per sweep from the scan's odometry and turns,
// mount -> laser per line, base -> camera per image), /tf_static (base -> mount), odometry,
// one PointCloud2 per sweep, one LaserScan per line (planar fans), each image as a PNG CompressedImage with
// its CameraInfo. Scan s starts at 1300000000 + 100 s seconds, its sweep k 20 s later each.
void write_scan_bag(const std::filesystem::path& path, const std::vector<RawScan>& scans, const LinesOfPoints& lines,
                    const LaserFan& fan, const BagLayout& layout);

}  // namespace semap::bag
