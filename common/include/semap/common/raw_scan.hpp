#pragma once
// The raw_scan artifact (docs/artifacts.md): one scan pose's laser sweeps and colour images as
// the robot recorded them. Written by the simulator (and importers), read by colorize,
// registration and the octree.
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <map>
#include <vector>

namespace semap {

// A map's coordinates are floats: beyond 10 km from its origin they no longer hold a millimetre
// (float's 24-bit mantissa), and no building needs more. Poses, odometry and laser centres
// farther away are refused as bad input.
inline constexpr double kMaxCoordinate = 10000.0;
// InputError(file, "<what> ... beyond 10000 m") when `position` is not finite or too far out.
void check_position(const Eigen::Vector3d& position, const std::string& file, const std::string& what);

class H5File;

struct RawSweep {
  std::vector<Eigen::Vector3f> points;  // in the sweep's base frame
  Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();
  Eigen::Isometry3d base_from_sweep = Eigen::Isometry3d::Identity();  // scan frame from sweep frame
};

struct RawImage {
  int sweep = 0;  // the sweep whose base frame base_from_camera refers to
  int width = 0, height = 0;
  std::vector<std::uint8_t> png;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Isometry3d base_from_camera = Eigen::Isometry3d::Identity();  // optical camera frame
};

struct RawScan {
  std::int64_t index = 0;
  double odometry_x = 0, odometry_y = 0, odometry_yaw = 0;  // the pose estimate in the map
  std::vector<RawSweep> sweeps;
  std::vector<RawImage> images;
  std::size_t point_count() const;
};

// Datasets and attributes only; the caller adds provenance and closes the file.
void write_raw_scan(H5File& file, const RawScan& scan);
// Checks the artifact type and schema, then reads; InputError naming the file otherwise.
// Without images: the sweeps alone (ray casting and differencing need no pixels).
RawScan read_raw_scan(const std::filesystem::path& path, bool with_images = true);

std::vector<double> matrix_row_major(const Eigen::Isometry3d& transform);
// A pose on the floor (odometry, true poses): x, y in m and yaw in rad about z.
Eigen::Isometry3d planar_isometry(double x, double y, double yaw);
// InputError naming `origin` when the 16 values are not a rigid transform.
Eigen::Isometry3d rigid_from_row_major(const std::vector<double>& values, const std::string& origin);

// semap-register's `poses` or semap-slam's `slam_poses`: each scan's name, map-from-scan and whether it registered.
struct ScanPoses {
  std::vector<std::string> names;
  std::vector<Eigen::Isometry3d> map_from_scan;
  std::vector<bool> registered;
  std::vector<Eigen::Isometry3d> odometry;  // the guess each scan started from (empty when the file has none)
  // Per scan, the registration's correction of each sweep it aligned (scan from corrected
  // sweep); empty for a scan without them (one sweep, no local step, SLAM's poses).
  std::vector<std::map<int, Eigen::Isometry3d>> scan_from_sweep;
  // The correction of `sweep` of scan `scan` (identity where the scan has none); false for a
  // sweep the registration left out of the map (its turn unchecked).
  bool sweep_correction(std::size_t scan, int sweep, Eigen::Isometry3d& out) const;
};
ScanPoses read_scan_poses(const std::filesystem::path& path);  // InputError naming the file

}  // namespace semap
