#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "bag_layout.hpp"
#include "ros_convert.hpp"
#include "semap/common/error.hpp"

namespace semap::bag {
namespace {

// The simulated clock: March 2011 (the paper's year; ROS treats time 0 as "unset"), wide gaps
// between poses.
constexpr double kFirstScan = 1300000000.0, kScanPeriod = 100.0, kSweepPeriod = 20.0;
constexpr double kFirstLine = 0.1, kLinePeriod = 0.05, kFirstImage = 10.0, kImagePeriod = 0.5;

void write_transform(rosbag::Bag& bag, const std::string& topic, const ros::Time& time, const std::string& parent, const std::string& child,
                     const Eigen::Isometry3d& parent_from_child) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = time;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform = to_transform_msg(parent_from_child);
  tf2_msgs::TFMessage msg;
  msg.transforms.push_back(t);
  bag.write(topic, t.header.stamp, msg);
}

sensor_msgs::PointCloud2 cloud_message(const RawSweep& sweep, double time, const std::string& frame) {
  sensor_msgs::PointCloud2 msg;
  msg.header.stamp = to_ros_time(time);
  msg.header.frame_id = frame;
  msg.height = 1;
  msg.width = std::uint32_t(sweep.points.size());
  for (std::uint32_t f = 0; f < 3; ++f) {
    sensor_msgs::PointField field;
    field.name = std::string(1, char('x' + f));
    field.offset = 4 * f;
    field.datatype = sensor_msgs::PointField::FLOAT32;
    field.count = 1;
    msg.fields.push_back(field);
  }
  msg.is_bigendian = false;
  msg.point_step = 12;
  msg.row_step = 12 * msg.width;
  msg.is_dense = true;
  msg.data.resize(std::size_t(msg.row_step));
  for (std::size_t i = 0; i < sweep.points.size(); ++i) std::memcpy(&msg.data[12 * i], sweep.points[i].data(), 12);
  return msg;
}

// The laser frame of a tilt line: at the mount, pitched so that its x axis rises by `tilt`.
Eigen::Isometry3d mount_from_laser(double tilt) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(-tilt, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return t;
}

// A sweep as its tilt lines: each point back to its beam's range, NaN where a beam had no return.
void write_lines(rosbag::Bag& bag, const RawSweep& sweep, const std::vector<std::uint16_t>& line_of_point, const LaserFan& fan,
                 const BagLayout& layout, double start, const Eigen::Vector3f& mount) {
  if (line_of_point.size() != sweep.points.size()) throw InternalError("write_scan_bag: a sweep's lines do not match its points");
  std::vector<sensor_msgs::LaserScan> line_messages(fan.tilt_rad.size());
  for (std::size_t l = 0; l < fan.tilt_rad.size(); ++l) {
    auto& m = line_messages[l];
    m.header.stamp = to_ros_time(start + kFirstLine + kLinePeriod * double(l));
    m.header.frame_id = layout.laser_frame;
    m.angle_min = float(fan.angle_min);
    m.angle_increment = float(fan.angle_increment);
    m.angle_max = float(fan.angle_min + fan.angle_increment * (fan.beams - 1));
    m.range_min = float(fan.range_min);
    m.range_max = float(fan.range_max);
    m.ranges.assign(std::size_t(fan.beams), std::numeric_limits<float>::quiet_NaN());
  }
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    const std::size_t l = line_of_point[i];
    if (l >= fan.tilt_rad.size()) throw InternalError("write_scan_bag: a point's tilt line is out of range");
    const Eigen::Vector3d in_laser = mount_from_laser(fan.tilt_rad[l]).inverse() * (sweep.points[i] - mount).cast<double>();
    const double azimuth = std::atan2(in_laser.y(), in_laser.x());
    const long beam = std::lround((azimuth - fan.angle_min) / fan.angle_increment);
    if (beam < 0 || beam >= fan.beams) throw InternalError("write_scan_bag: a point lies outside the laser's fan");
    line_messages[l].ranges[std::size_t(beam)] = float(in_laser.norm());
  }
  for (std::size_t l = 0; l < line_messages.size(); ++l) {
    write_transform(bag, "/tf", line_messages[l].header.stamp, layout.laser_mount_frame, layout.laser_frame, mount_from_laser(fan.tilt_rad[l]));
    bag.write(layout.scan_topic, line_messages[l].header.stamp, line_messages[l]);
  }
}

}  // namespace

void write_scan_bag(const std::filesystem::path& path, const std::vector<RawScan>& scans, const LinesOfPoints& lines,
                    const LaserFan& fan, const BagLayout& layout) {
  if (scans.empty()) throw InternalError("write_scan_bag: no scans");
  if (lines.size() != scans.size()) throw InternalError("write_scan_bag: lines of points do not match the scans");
  const Eigen::Vector3f mount = scans.front().sweeps.at(0).sensor_origin;
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  bag.setCompression(rosbag::compression::LZ4);
  Eigen::Isometry3d base_from_mount = Eigen::Isometry3d::Identity();
  base_from_mount.translation() = mount.cast<double>();
  write_transform(bag, "/tf_static", to_ros_time(kFirstScan), layout.base_frame, layout.laser_mount_frame, base_from_mount);

  for (std::size_t s = 0; s < scans.size(); ++s) {
    const RawScan& scan = scans[s];
    const Eigen::Isometry3d fixed_from_scan = planar_isometry(scan.odometry_x, scan.odometry_y, scan.odometry_yaw);
    for (std::size_t k = 0; k < scan.sweeps.size(); ++k) {
      const RawSweep& sweep = scan.sweeps[k];
      if ((sweep.sensor_origin - mount).norm() > 1e-6f) throw InternalError("write_scan_bag: the laser mount moved between sweeps");
      const double start = kFirstScan + kScanPeriod * double(s) + kSweepPeriod * double(k);
      const Eigen::Isometry3d fixed_from_base = fixed_from_scan * sweep.base_from_sweep;
      // The base stands still through the sweep: its pose at the start and the end of it.
      for (double t : {start, start + kSweepPeriod - 1.0}) {
        write_transform(bag, "/tf", to_ros_time(t), layout.fixed_frame, layout.base_frame, fixed_from_base);
        nav_msgs::Odometry odometry;
        odometry.header.stamp = to_ros_time(t);
        odometry.header.frame_id = layout.fixed_frame;
        odometry.child_frame_id = layout.base_frame;
        const auto pose = to_transform_msg(fixed_from_base);
        odometry.pose.pose.position.x = pose.translation.x;
        odometry.pose.pose.position.y = pose.translation.y;
        odometry.pose.pose.position.z = pose.translation.z;
        odometry.pose.pose.orientation = pose.rotation;
        bag.write(layout.odometry_topic, odometry.header.stamp, odometry);
      }
      bag.write(layout.cloud_topic, to_ros_time(start), cloud_message(sweep, start, layout.base_frame));

      if (fan.planar) write_lines(bag, sweep, lines[s].at(k), fan, layout, start, mount);

      int j_in_sweep = 0;
      for (const RawImage& image : scan.images) {
        if (image.sweep != int(k)) continue;
        const ros::Time t = to_ros_time(start + kFirstImage + kImagePeriod * j_in_sweep++);
        write_transform(bag, "/tf", t, layout.base_frame, layout.camera_frame, image.base_from_camera);
        sensor_msgs::CompressedImage picture;
        picture.header.stamp = t;
        picture.header.frame_id = layout.camera_frame;
        picture.format = "rgb8; png compressed bgr8";
        picture.data = image.png;
        bag.write(layout.image_topic, picture.header.stamp, picture);
        sensor_msgs::CameraInfo info;
        info.header = picture.header;
        info.width = std::uint32_t(image.width);
        info.height = std::uint32_t(image.height);
        info.distortion_model = "plumb_bob";
        info.D.assign(5, 0.0);
        info.K = {image.fx, 0, image.cx, 0, image.fy, image.cy, 0, 0, 1};
        info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        info.P = {image.fx, 0, image.cx, 0, 0, image.fy, image.cy, 0, 0, 0, 1, 0};
        bag.write(layout.camera_info_topic, info.header.stamp, info);
      }
    }
  }
  bag.close();
}

}  // namespace semap::bag
