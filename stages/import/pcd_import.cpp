#include "pcd_import.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/image.hpp"
#include "semap/common/log.hpp"
#include "semap/common/pcd_io.hpp"

namespace semap::pcd_import {
namespace {

Eigen::Isometry3d tum_pose(const std::vector<double>& v, const std::string& where) {
  const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
  if (std::abs(q.norm() - 1) > 1e-3)
    throw InputError(where, "the quaternion qx qy qz qw has length " + std::to_string(q.norm()) + ", not 1");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
  return t;
}

// Least squares u = fx * x / z + cx (and v likewise) over an organized cloud's valid pixels;
// false when the cloud is not a pinhole image in its own frame (residual over half a pixel).
bool fit_intrinsics(const PointCloud& cloud, RawImage& image) {
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    std::size_t n = 0;
    for (std::uint32_t v = 0; v < cloud.height; ++v)
      for (std::uint32_t u = 0; u < cloud.width; ++u) {
        const Eigen::Vector3f& p = cloud.points[std::size_t(v) * cloud.width + u];
        if (!p.allFinite() || p.z() <= 0) continue;
        const Eigen::Vector2d row(double(p[axis]) / p.z(), 1.0);
        normal += row * row.transpose();
        rhs += row * double(axis == 0 ? u : v);
        ++n;
      }
    if (n < 100 || std::abs(normal.determinant()) < 1e-12) return false;
    const Eigen::Vector2d solution = normal.ldlt().solve(rhs);
    double residual = 0;
    for (std::uint32_t v = 0; v < cloud.height; ++v)
      for (std::uint32_t u = 0; u < cloud.width; ++u) {
        const Eigen::Vector3f& p = cloud.points[std::size_t(v) * cloud.width + u];
        if (!p.allFinite() || p.z() <= 0) continue;
        const double e = solution[0] * p[axis] / p.z() + solution[1] - double(axis == 0 ? u : v);
        residual += e * e;
      }
    if (std::sqrt(residual / double(n)) > 0.5 || solution[0] <= 0) return false;
    (axis == 0 ? image.fx : image.fy) = solution[0];
    (axis == 0 ? image.cx : image.cy) = solution[1];
  }
  return true;
}

}  // namespace

std::vector<Eigen::Isometry3d> read_poses_file(const std::filesystem::path& path, std::size_t scans) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot be read");
  std::vector<Eigen::Isometry3d> poses;
  std::vector<double> rows;  // four-number lines gathered into a matrix
  std::size_t width = 0;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::vector<double> values;
    std::string token;
    while (fields >> token) {
      try {
        std::size_t used = 0;
        values.push_back(std::stod(token, &used));
        if (used != token.size()) throw std::invalid_argument(token);
      } catch (const std::exception&) {
        throw InputError(path.string(), "line " + std::to_string(number) + ": '" + token + "' is not a number");
      }
    }
    if (values.empty()) continue;
    const std::string where = path.string() + ": line " + std::to_string(number);
    for (double v : values)
      if (!std::isfinite(v)) throw InputError(where, "a value is not finite");
    if (width == 0) width = values.size();
    if (values.size() != width || (width != 8 && width != 16 && width != 4))
      throw InputError(where, "has " + std::to_string(values.size()) +
                                  " numbers: a poses file has 8 per line (TUM: t x y z qx qy qz qw), 16 (a 4x4) or 4 (rows of a 4x4), the same on every line");
    if (width == 8) {
      poses.push_back(tum_pose(values, where));
      check_position(poses.back().translation(), where, "the pose");
    } else if (width == 16) {
      poses.push_back(rigid_from_row_major(values, where));
    } else {
      rows.insert(rows.end(), values.begin(), values.end());
      if (rows.size() == 16) {
        poses.push_back(rigid_from_row_major(rows, where));
        rows.clear();
      }
    }
  }
  if (!rows.empty()) throw InputError(path.string(), "ends in the middle of a 4x4 matrix");
  if (poses.size() != scans)
    throw InputError(path.string(), "has " + std::to_string(poses.size()) + " poses for " + std::to_string(scans) + " scans");
  return poses;
}

RawScan raw_scan_from_cloud(const std::filesystem::path& cloud_path, const Eigen::Isometry3d& world_from_cloud, std::int64_t index,
                            const CameraOptions& camera) {
  const PointCloud cloud = read_pcd(cloud_path);
  RawScan scan;
  scan.index = index;
  scan.odometry_x = world_from_cloud.translation().x();
  scan.odometry_y = world_from_cloud.translation().y();
  scan.odometry_yaw = std::atan2(world_from_cloud.linear()(1, 0), world_from_cloud.linear()(0, 0));
  const Eigen::Isometry3d base_from_cloud = planar_isometry(scan.odometry_x, scan.odometry_y, scan.odometry_yaw).inverse() * world_from_cloud;
  RawSweep sweep;
  sweep.points.reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (p.allFinite()) sweep.points.push_back((base_from_cloud * p.cast<double>()).cast<float>());
  if (sweep.points.empty()) throw InputError(cloud_path.string(), "has no finite point");
  sweep.sensor_origin = (base_from_cloud * cloud.sensor_origin.cast<double>()).cast<float>();  // PCD's VIEWPOINT
  scan.sweeps.push_back(std::move(sweep));

  RawImage image;
  image.base_from_camera = base_from_cloud;
  bool have = false;
  for (const char* extension : {".png", ".jpg"}) {
    const auto picture = std::filesystem::path(cloud_path).replace_extension(extension);
    if (have || !std::filesystem::exists(picture)) continue;
    if (!(camera.fx > 0 && camera.fy > 0))
      throw InputError(picture.string(), "an image beside the cloud but no intrinsics (set import.camera_fx, camera_fy, camera_cx, camera_cy)");
    const std::string bytes = read_file(picture);
    const Image decoded = decode_png(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), picture.string());
    image.width = decoded.width;
    image.height = decoded.height;
    image.png = encode_png(decoded);
    image.fx = camera.fx, image.fy = camera.fy, image.cx = camera.cx, image.cy = camera.cy;
    have = true;
  }
  if (!have && camera.image_from_organized && cloud.height > 1 && cloud.has_rgb()) {
    Image pixels;
    pixels.width = int(cloud.width);
    pixels.height = int(cloud.height);
    pixels.rgb.resize(cloud.size() * 3);
    for (std::size_t i = 0; i < cloud.size(); ++i)
      for (int c = 0; c < 3; ++c) pixels.rgb[3 * i + std::size_t(c)] = std::uint8_t((cloud.rgb[i] >> (16 - 8 * c)) & 255);
    image.width = pixels.width;
    image.height = pixels.height;
    // The pixels are the cloud's own projection: its intrinsics are fitted, whatever camera is configured.
    have = fit_intrinsics(cloud, image);
    if (!have) log().warn("{}: organized and coloured, but not a pinhole image in its own frame: no image", cloud_path.string());
    if (have) image.png = encode_png(pixels);
  }
  if (have) scan.images.push_back(std::move(image));
  return scan;
}

}  // namespace semap::pcd_import
