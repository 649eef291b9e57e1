#pragma once
// Folders of PCD scans to raw scans: one scan pose per PCD (any field layout PCL writes,
// organized or not, ASCII / binary / binary_compressed), placed by a poses file, with an
// optional colour image per scan.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <vector>

#include "semap/common/raw_scan.hpp"

namespace semap::pcd_import {

// A poses file: TUM lines `t x y z qx qy qz qw`, or one 4x4 per scan (16 numbers on a line, or
// four lines of four); `#` starts a comment. InputError naming the file and line for anything
// else, for non-unit quaternions, non-rigid matrices, and for a count other than `scans`.
std::vector<Eigen::Isometry3d> read_poses_file(const std::filesystem::path& path, std::size_t scans);

struct CameraOptions {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels; 0: no intrinsics given
  bool image_from_organized = true;       // an organized coloured cloud is its own image
};

// One raw scan from a cloud at world_from_cloud. The raw scan's odometry is the pose's planar
// part (x, y, yaw); its height, roll and pitch move the points, so nothing of the pose is lost.
// The image is `<stem>.png` or `<stem>.jpg` beside the cloud, seen from the cloud's own frame
// (an optical frame: z forward, x right, y down) with the given intrinsics; without one, an
// organized cloud with colour gives its pixels and the intrinsics fitted to its points (the
// configured ones are for images beside the clouds).
RawScan raw_scan_from_cloud(const std::filesystem::path& cloud_path, const Eigen::Isometry3d& world_from_cloud, std::int64_t index,
                            const CameraOptions& camera);

}  // namespace semap::pcd_import
