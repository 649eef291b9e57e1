#include "semap/common/raw_scan.hpp"

#include <cmath>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/text.hpp"

namespace semap {

std::size_t RawScan::point_count() const {
  std::size_t n = 0;
  for (const auto& s : sweeps) n += s.points.size();
  return n;
}

Eigen::Isometry3d planar_isometry(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, 0);
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

std::vector<double> matrix_row_major(const Eigen::Isometry3d& t) {
  std::vector<double> out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out.push_back(t.matrix()(r, c));
  return out;
}

void check_position(const Eigen::Vector3d& position, const std::string& file, const std::string& what) {
  if (!position.allFinite() || position.cwiseAbs().maxCoeff() > kMaxCoordinate)
    throw InputError(file, what + " is not finite or lies beyond the " + std::to_string(int(kMaxCoordinate)) +
                               " m a map's float coordinates hold to a millimetre");
}

Eigen::Isometry3d rigid_from_row_major(const std::vector<double>& v, const std::string& origin) {
  if (v.size() != 16) throw InputError(origin, "a transform needs 16 values");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[std::size_t(4 * r + c)];
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  if (!m.allFinite() || (rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 ||
      std::abs(rotation.determinant() - 1) > 1e-4 || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw InputError(origin, "is not a rigid transform");
  check_position(m.topRightCorner<3, 1>(), origin, "its translation");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix() = m;
  return t;
}

void write_raw_scan(H5File& file, const RawScan& scan) {
  file.write<double>("/odometry", {scan.odometry_x, scan.odometry_y, scan.odometry_yaw}, {3});
  file.set_attribute("/", "scan_index", scan.index);
  for (std::size_t k = 0; k < scan.sweeps.size(); ++k) {
    const RawSweep& sweep = scan.sweeps[k];
    const std::string g = "/sweeps/" + std::to_string(k);
    std::vector<float> points;
    points.reserve(sweep.points.size() * 3);
    for (const auto& p : sweep.points) points.insert(points.end(), {p.x(), p.y(), p.z()});
    file.write<float>(g + "/points", points, {sweep.points.size(), 3});
    file.write<float>(g + "/sensor_origin", {sweep.sensor_origin.x(), sweep.sensor_origin.y(), sweep.sensor_origin.z()}, {3});
    file.write<double>(g + "/base_from_sweep", matrix_row_major(sweep.base_from_sweep), {4, 4});
  }
  for (std::size_t j = 0; j < scan.images.size(); ++j) {
    const RawImage& image = scan.images[j];
    const std::string g = "/images/" + std::to_string(j);
    file.write<std::uint8_t>(g + "/png", image.png, {image.png.size()});
    file.write<double>(g + "/intrinsics", {image.fx, image.fy, image.cx, image.cy}, {4});
    file.write<double>(g + "/base_from_camera", matrix_row_major(image.base_from_camera), {4, 4});
    file.set_attribute(g, "sweep", std::int64_t(image.sweep));
    file.set_attribute(g, "width", std::int64_t(image.width));
    file.set_attribute(g, "height", std::int64_t(image.height));
  }
}

RawScan read_raw_scan(const std::filesystem::path& path, bool with_images) {
  const H5File file = H5File::open_read(path);
  check_schema(file, "raw_scan");
  const std::string name = path.string();
  RawScan scan;
  scan.index = file.has_attribute("/", "scan_index") ? file.integer_attribute("/", "scan_index") : 0;
  const auto odometry = file.read<double>("/odometry").data;
  if (odometry.size() != 3) throw InputError(name, "dataset /odometry is not [3]");
  for (double v : odometry)
    if (!std::isfinite(v)) throw InputError(name, "odometry is not finite");
  check_position(Eigen::Vector3d(odometry[0], odometry[1], 0), name, "the odometry");
  scan.odometry_x = odometry[0];
  scan.odometry_y = odometry[1];
  scan.odometry_yaw = odometry[2];
  // Groups are numbered 0, 1, ...; read them in number order, not name order.
  const std::size_t sweeps = file.list("/sweeps").size();
  for (std::size_t k = 0; k < sweeps; ++k) {
    const std::string g = "/sweeps/" + std::to_string(k);
    const auto points = file.read<float>(g + "/points");
    if (points.dims.size() != 2 || points.dims[1] != 3) throw InputError(name, "dataset " + g + "/points is not [n, 3]");
    RawSweep sweep;
    sweep.points.resize(points.dims[0]);
    for (std::size_t i = 0; i < sweep.points.size(); ++i)
      sweep.points[i] = Eigen::Vector3f(points.data[3 * i], points.data[3 * i + 1], points.data[3 * i + 2]);
    const auto origin = file.read<float>(g + "/sensor_origin").data;
    if (origin.size() != 3) throw InputError(name, "dataset " + g + "/sensor_origin is not [3]");
    sweep.sensor_origin = Eigen::Vector3f(origin[0], origin[1], origin[2]);
    check_position(sweep.sensor_origin.cast<double>(), name, "dataset " + g + "/sensor_origin (the laser's centre)");
    sweep.base_from_sweep = rigid_from_row_major(file.read<double>(g + "/base_from_sweep").data, name + ": " + g + "/base_from_sweep");
    scan.sweeps.push_back(std::move(sweep));
  }
  const std::size_t images = with_images && file.exists("/images") ? file.list("/images").size() : 0;
  for (std::size_t j = 0; j < images; ++j) {
    const std::string g = "/images/" + std::to_string(j);
    RawImage image;
    image.png = file.read<std::uint8_t>(g + "/png").data;
    const auto k = file.read<double>(g + "/intrinsics").data;
    if (k.size() != 4) throw InputError(name, "dataset " + g + "/intrinsics is not [4]");
    image.fx = k[0];
    image.fy = k[1];
    image.cx = k[2];
    image.cy = k[3];
    image.base_from_camera = rigid_from_row_major(file.read<double>(g + "/base_from_camera").data, name + ": " + g + "/base_from_camera");
    image.sweep = int(file.integer_attribute(g, "sweep"));
    image.width = int(file.integer_attribute(g, "width"));
    image.height = int(file.integer_attribute(g, "height"));
    if (image.sweep < 0 || image.sweep >= int(scan.sweeps.size())) throw InputError(name, g + "@sweep names no sweep");
    // under a pixel a whole field of view falls into one pixel: no camera has such a focal length
    if (!(image.fx >= 1 && image.fy >= 1) || !std::isfinite(image.fx) || !std::isfinite(image.fy))
      throw InputError(name, g + "/intrinsics has a focal length that is not a number of at least 1 pixel");
    if (!std::isfinite(image.cx) || !std::isfinite(image.cy)) throw InputError(name, g + "/intrinsics has a principal point that is not finite");
    scan.images.push_back(std::move(image));
  }
  return scan;
}

ScanPoses read_scan_poses(const std::filesystem::path& path) {
  const H5File file = H5File::open_read(path);
  // Registration's poses or SLAM's: both give each scan's map-from-scan.
  const bool slam = file.has_attribute("/", "artifact_type") && file.string_attribute("/", "artifact_type") == "slam_poses";
  check_schema(file, slam ? "slam_poses" : "poses");
  const auto transforms = file.read<double>("/map_from_scan").data;
  const auto registered = file.read<std::int32_t>("/registered").data;
  ScanPoses poses;
  poses.names = split(file.string_attribute("/map_from_scan", "scans"), ',');
  if (poses.names.size() * 16 != transforms.size() || registered.size() != poses.names.size())
    throw InputError(path.string(), "its scan names and poses disagree in number");
  // The k-th 4 x 4 row-major transform of a dataset's data.
  const auto transform_at = [&](const std::vector<double>& data, std::size_t k, const std::string& what) {
    const std::vector<double> rows(data.begin() + long(16 * k), data.begin() + long(16 * k + 16));
    return rigid_from_row_major(rows, path.string() + " " + what);
  };
  for (std::size_t i = 0; i < poses.names.size(); ++i) {
    poses.map_from_scan.push_back(transform_at(transforms, i, poses.names[i]));
    poses.registered.push_back(registered[i] != 0);
  }
  if (file.exists("/odometry")) {
    const auto guesses = file.read<double>("/odometry").data;
    if (guesses.size() != transforms.size()) throw InputError(path.string(), "/odometry and /map_from_scan disagree in number");
    for (std::size_t i = 0; i < poses.names.size(); ++i)
      poses.odometry.push_back(transform_at(guesses, i, "/odometry " + poses.names[i]));
  }
  poses.scan_from_sweep.resize(poses.names.size());
  if (file.exists("/local/scan_from_sweep")) {
    const auto scans = file.read<std::int32_t>("/local/corrected_scan").data;
    const auto sweeps = file.read<std::int32_t>("/local/corrected_sweep").data;
    const auto corrections = file.read<double>("/local/scan_from_sweep").data;
    if (sweeps.size() != scans.size() || corrections.size() != 16 * scans.size())
      throw InputError(path.string(),
                       "/local/corrected_scan, /local/corrected_sweep and /local/scan_from_sweep disagree in number");
    for (std::size_t k = 0; k < scans.size(); ++k) {
      if (scans[k] < 0 || std::size_t(scans[k]) >= poses.names.size())
        throw InputError(path.string(), "/local/corrected_scan names a scan it does not have");
      poses.scan_from_sweep[std::size_t(scans[k])][sweeps[k]] = transform_at(corrections, k, "/local/scan_from_sweep");
    }
  }
  return poses;
}

bool ScanPoses::sweep_correction(std::size_t scan, int sweep, Eigen::Isometry3d& out) const {
  out = Eigen::Isometry3d::Identity();
  if (scan >= scan_from_sweep.size() || scan_from_sweep[scan].empty()) return true;
  const auto it = scan_from_sweep[scan].find(sweep);
  if (it == scan_from_sweep[scan].end()) return false;
  out = it->second;
  return true;
}

}  // namespace semap
