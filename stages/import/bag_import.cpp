#include "bag_import.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>

#include "ros_convert.hpp"
#include <console_bridge/console.h>

#include "semap/common/error.hpp"
#include "semap/common/image.hpp"
#include "semap/common/log.hpp"

namespace semap::bag {
namespace {

struct SweepRecord {
  double start = 0;                   // bag time of its first line (or the cloud's stamp)
  Eigen::Isometry3d fixed_from_base;  // at the start
  RawSweep sweep;                     // points in the base frame at the start
};

struct ImageRecord {
  double stamp = 0;
  RawImage image;                     // base_from_camera still in the fixed frame: fixed_from_camera
};

class BagReader {
 public:
  BagReader(const std::filesystem::path& path, const BagImportOptions& options) : path_(path), options_(options) {
    // rosbag's own complaints (console_bridge, on stderr) would come before our one line
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
    check_bag_structure(path);
    try {
      bag_.open(path.string(), rosbag::bagmode::Read);
    } catch (const rosbag::BagException& e) {
      throw InputError(path.string(), std::string("not a readable ROS 1 bag (") + e.what() + ")");
    }
    rosbag::View all(bag_);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) types_[c->topic] = c->datatype;
    begin_ = all.getBeginTime().toSec();
    end_ = all.getEndTime().toSec();
  }

  std::string name() const { return path_.string(); }

  // The topic's type, checked against what is accepted; InputError naming what the bag has.
  std::string require_topic(const std::string& topic, const std::vector<std::string>& accepted, const std::string& hint = "") {
    const auto it = types_.find(topic);
    if (it == types_.end()) {
      std::string have;
      for (const auto& [t, type] : types_) have += (have.empty() ? "" : ", ") + t;
      throw InputError(name(), "no messages on " + topic + " (topics in the bag: " + (have.empty() ? "none" : have) + ")" + hint);
    }
    for (const auto& a : accepted)
      if (it->second == a) return a;
    std::string list;
    for (const auto& a : accepted) list += (list.empty() ? "" : " or ") + a;
    throw InputError(name(), topic + " carries " + it->second + ", not " + list);
  }

  void load_tf() {
    buffer_ = std::make_unique<tf2::BufferCore>(ros::Duration(std::max(10.0, end_ - begin_ + 10.0)));
    std::vector<std::string> topics;
    for (const char* t : {"/tf", "/tf_static"})
      if (types_.count(t)) topics.push_back(t);
    if (topics.empty()) throw InputError(name(), "no /tf or /tf_static messages: the frames cannot be related");
    rosbag::View view(bag_, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& m : view) {
      const auto msg = m.instantiate<tf2_msgs::TFMessage>();
      if (!msg) throw InputError(name(), m.getTopic() + " carries " + m.getDataType() + ", not tf2_msgs/TFMessage");
      for (const auto& t : msg->transforms) {
        const auto& q = t.transform.rotation;
        if (std::abs(std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w) - 1) > 1e-3)
          throw InputError(name(), m.getTopic() + ": the transform " + t.header.frame_id + " -> " + t.child_frame_id + " at t=" +
                                       std::to_string(t.header.stamp.toSec()) + " has a non-unit quaternion");
        buffer_->setTransform(t, "bag", m.getTopic() == "/tf_static");
      }
    }
  }

  // target_from_source at `time`; InputError naming the frames when tf cannot say.
  // Stamps stay ros::Time: a lookup exactly at a sample returns that sample.
  Eigen::Isometry3d lookup(const std::string& target, const std::string& source, const ros::Time& time) const {
    try {
      return from_transform_msg(buffer_->lookupTransform(target, source, time).transform);
    } catch (const tf2::TransformException& e) {
      throw InputError(name(), "tf has no transform from " + source + " to " + target + " at t=" + std::to_string(time.toSec()) + " (" +
                                   one_line(e.what()) + ")");
    }
  }

  std::vector<SweepRecord> sweeps_from_clouds();
  std::vector<SweepRecord> sweeps_from_lines();
  std::vector<ImageRecord> images();
  std::vector<std::pair<double, Eigen::Isometry3d>> pose_messages();

 private:
  std::filesystem::path path_;
  const BagImportOptions& options_;
  rosbag::Bag bag_;
  std::map<std::string, std::string> types_;
  double begin_ = 0, end_ = 0;
  std::unique_ptr<tf2::BufferCore> buffer_;
};

// A PointCloud2's x, y, z (float32 or float64, little-endian), NaN points skipped.
std::vector<Eigen::Vector3d> cloud_points(const sensor_msgs::PointCloud2& cloud, const std::string& origin) {
  int offset[3] = {-1, -1, -1}, type[3] = {0, 0, 0};
  for (const auto& f : cloud.fields)
    for (int a = 0; a < 3; ++a)
      if (f.name == std::string(1, char('x' + a))) {
        offset[a] = int(f.offset);
        type[a] = f.datatype;
      }
  for (int a = 0; a < 3; ++a) {
    if (offset[a] < 0) throw InputError(origin, "a PointCloud2 without an " + std::string(1, char('x' + a)) + " field");
    if (type[a] != sensor_msgs::PointField::FLOAT32 && type[a] != sensor_msgs::PointField::FLOAT64)
      throw InputError(origin, "a PointCloud2 whose " + std::string(1, char('x' + a)) + " is neither float32 nor float64");
    if (std::size_t(offset[a]) + (type[a] == sensor_msgs::PointField::FLOAT32 ? 4 : 8) > cloud.point_step)
      throw InputError(origin, "a PointCloud2 whose fields lie outside its point_step");
  }
  if (cloud.is_bigendian) throw InputError(origin, "a big-endian PointCloud2 (not supported)");
  const std::size_t count = std::size_t(cloud.width) * cloud.height;
  if (cloud.row_step < std::size_t(cloud.width) * cloud.point_step || cloud.data.size() < std::size_t(cloud.row_step) * cloud.height)
    throw InputError(origin, "a PointCloud2 whose data is shorter than width x height points");
  std::vector<Eigen::Vector3d> points;
  points.reserve(count);
  for (std::uint32_t r = 0; r < cloud.height; ++r)
    for (std::uint32_t c = 0; c < cloud.width; ++c) {
      const std::uint8_t* p = &cloud.data[std::size_t(r) * cloud.row_step + std::size_t(c) * cloud.point_step];
      Eigen::Vector3d v;
      for (int a = 0; a < 3; ++a) {
        if (type[a] == sensor_msgs::PointField::FLOAT32) {
          float f;
          std::memcpy(&f, p + offset[a], 4);
          v[a] = f;
        } else {
          std::memcpy(&v[a], p + offset[a], 8);
        }
      }
      if (v.allFinite()) points.push_back(v);
    }
  return points;
}

std::vector<SweepRecord> BagReader::sweeps_from_clouds() {
  const auto& l = options_.layout;
  require_topic(l.cloud_topic, {"sensor_msgs/PointCloud2"});
  std::vector<SweepRecord> sweeps;
  rosbag::View view(bag_, rosbag::TopicQuery(l.cloud_topic));
  for (const rosbag::MessageInstance& m : view) {
    const auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
    const ros::Time& t = cloud->header.stamp;
    SweepRecord r;
    r.start = t.toSec();
    r.fixed_from_base = lookup(l.fixed_frame, l.base_frame, t);
    const Eigen::Isometry3d base_from_cloud = lookup(l.base_frame, cloud->header.frame_id, t);
    for (const auto& p : cloud_points(*cloud, name() + ": " + l.cloud_topic)) r.sweep.points.push_back((base_from_cloud * p).cast<float>());
    r.sweep.sensor_origin = lookup(l.base_frame, l.laser_mount_frame, t).translation().cast<float>();
    sweeps.push_back(std::move(r));
  }
  return sweeps;
}

std::vector<SweepRecord> BagReader::sweeps_from_lines() {
  const auto& l = options_.layout;
  require_topic(l.scan_topic, {"sensor_msgs/LaserScan"});
  std::vector<SweepRecord> sweeps;
  double last_time = -1, last_tilt = 0;
  int direction = 0;  // +1 rising, -1 falling, 0 not yet known
  rosbag::View view(bag_, rosbag::TopicQuery(l.scan_topic));
  for (const rosbag::MessageInstance& m : view) {
    const auto line = m.instantiate<sensor_msgs::LaserScan>();
    const ros::Time& stamp = line->header.stamp;
    const double t = stamp.toSec();
    const Eigen::Isometry3d fixed_from_base = lookup(l.fixed_frame, l.base_frame, stamp);
    const Eigen::Isometry3d base_from_laser = lookup(l.base_frame, line->header.frame_id, stamp);
    const double tilt = std::asin(std::clamp(base_from_laser.linear()(2, 0), -1.0, 1.0));
    // A sweep ends at a pause, where the tilt turns back, or where the base has moved.
    bool new_sweep = sweeps.empty() || t - last_time > options_.sweep_gap;
    if (!new_sweep) {
      const int step = tilt > last_tilt ? 1 : (tilt < last_tilt ? -1 : 0);
      if (direction != 0 && step != 0 && step != direction) new_sweep = true;
      else if (step != 0) direction = step;
      const Eigen::Isometry3d moved = sweeps.back().fixed_from_base.inverse() * fixed_from_base;
      if (moved.translation().norm() > 0.01 || Eigen::AngleAxisd(moved.linear()).angle() > 0.5 * M_PI / 180) new_sweep = true;
    }
    if (new_sweep) {
      SweepRecord r;
      r.start = t;
      r.fixed_from_base = fixed_from_base;
      r.sweep.sensor_origin = lookup(l.base_frame, l.laser_mount_frame, stamp).translation().cast<float>();
      sweeps.push_back(std::move(r));
      direction = 0;
    }
    last_time = t;
    last_tilt = tilt;
    SweepRecord& r = sweeps.back();
    const Eigen::Isometry3d start_from_laser = r.fixed_from_base.inverse() * fixed_from_base * base_from_laser;
    for (std::size_t b = 0; b < line->ranges.size(); ++b) {
      const double range = line->ranges[b];
      if (!std::isfinite(range) || range < line->range_min || range > line->range_max) continue;
      const double angle = double(line->angle_min) + double(line->angle_increment) * double(b);
      r.sweep.points.push_back((start_from_laser * Eigen::Vector3d(range * std::cos(angle), range * std::sin(angle), 0)).cast<float>());
    }
  }
  return sweeps;
}

std::vector<ImageRecord> BagReader::images() {
  const auto& l = options_.layout;
  const std::string type = require_topic(l.image_topic, {"sensor_msgs/CompressedImage", "sensor_msgs/Image"});
  const std::string origin = name() + ": " + l.image_topic;
  std::vector<std::pair<double, sensor_msgs::CameraInfo>> infos;
  for (const rosbag::MessageInstance& m : rosbag::View(bag_, rosbag::TopicQuery(l.camera_info_topic))) {
    const auto info = m.instantiate<sensor_msgs::CameraInfo>();
    infos.emplace_back(info->header.stamp.toSec(), *info);
  }
  std::vector<ImageRecord> out;
  std::vector<Image> pixels;                       // raw images, encoded below
  std::vector<std::vector<std::uint8_t>> foreign;  // compressed, but not 8-bit RGB PNG: decoded below
  std::vector<const sensor_msgs::CameraInfo*> info_of;
  bool warned = false;
  for (const rosbag::MessageInstance& m : rosbag::View(bag_, rosbag::TopicQuery(l.image_topic))) {
    ImageRecord r;
    Image raw;
    std::vector<std::uint8_t> compressed;
    std::string frame;
    ros::Time stamp;
    if (type == "sensor_msgs/CompressedImage") {
      const auto msg = m.instantiate<sensor_msgs::CompressedImage>();
      // An 8-bit RGB PNG is kept as it is (what semap writes itself); anything else is re-encoded.
      if (!png_rgb8_size(msg->data, r.image.width, r.image.height)) compressed = msg->data;
      else r.image.png = msg->data;
      frame = msg->header.frame_id;
      stamp = msg->header.stamp;
    } else {
      const auto msg = m.instantiate<sensor_msgs::Image>();
      const std::string& e = msg->encoding;
      const int channels = (e == "rgb8" || e == "bgr8") ? 3 : (e == "rgba8" || e == "bgra8") ? 4 : (e == "mono8") ? 1 : 0;
      if (channels == 0) throw InputError(origin, "image encoding " + e + " (rgb8, bgr8, rgba8, bgra8 or mono8 are read)");
      if (msg->step < msg->width * std::uint32_t(channels) || msg->data.size() < std::size_t(msg->step) * msg->height)
        throw InputError(origin, "an image whose data is shorter than its size");
      raw.width = r.image.width = int(msg->width);
      raw.height = r.image.height = int(msg->height);
      raw.rgb.resize(std::size_t(raw.width) * std::size_t(raw.height) * 3);
      const bool bgr = e[0] == 'b';
      for (int v = 0; v < raw.height; ++v)
        for (int u = 0; u < raw.width; ++u) {
          const std::uint8_t* p = &msg->data[std::size_t(v) * msg->step + std::size_t(u) * std::size_t(channels)];
          std::uint8_t* q = &raw.rgb[(std::size_t(v) * std::size_t(raw.width) + std::size_t(u)) * 3];
          for (int c = 0; c < 3; ++c) q[c] = channels == 1 ? p[0] : p[bgr ? 2 - c : c];
        }
      frame = msg->header.frame_id;
      stamp = msg->header.stamp;
    }
    r.stamp = stamp.toSec();
    // Its CameraInfo: the one nearest in time.
    const sensor_msgs::CameraInfo* info = nullptr;
    double best = options_.max_stamp_offset;
    for (const auto& [info_stamp, candidate] : infos)
      if (std::abs(info_stamp - r.stamp) <= best) {
        best = std::abs(info_stamp - r.stamp);
        info = &candidate;
      }
    if (!info)
      throw InputError(origin, "no " + l.camera_info_topic + " within " + std::to_string(options_.max_stamp_offset) + " s of the image at t=" + std::to_string(r.stamp));
    bool distorted = false;
    for (double d : info->D) distorted |= d != 0;
    if (distorted && !options_.projection_matrix && !warned) {
      log().warn("{}: CameraInfo has distortion coefficients; semap's camera model is a pinhole: use rectified images and import.projection_matrix = true", origin);
      warned = true;
    }
    if (options_.projection_matrix) {
      r.image.fx = info->P[0], r.image.cx = info->P[2], r.image.fy = info->P[5], r.image.cy = info->P[6];
    } else {
      r.image.fx = info->K[0], r.image.cx = info->K[2], r.image.fy = info->K[4], r.image.cy = info->K[5];
    }
    if (!(r.image.fx > 0 && r.image.fy > 0)) throw InputError(origin, "its CameraInfo has no focal length");
    r.image.base_from_camera = lookup(l.fixed_frame, frame, stamp);
    out.push_back(std::move(r));
    pixels.push_back(std::move(raw));
    foreign.push_back(std::move(compressed));
    info_of.push_back(info);
  }
  // Decoding and encoding are the slow part and independent per image.
  tbb::parallel_for(std::size_t(0), out.size(), [&](std::size_t i) {
    if (!foreign[i].empty()) pixels[i] = decode_png(foreign[i], origin + " image " + std::to_string(i));
    if (out[i].image.png.empty()) {
      out[i].image.width = pixels[i].width;
      out[i].image.height = pixels[i].height;
      out[i].image.png = encode_png(pixels[i]);
    }
  });
  for (std::size_t i = 0; i < out.size(); ++i)
    if (int(info_of[i]->width) != out[i].image.width || int(info_of[i]->height) != out[i].image.height)
      throw InputError(origin, "image " + std::to_string(i) + " is " + std::to_string(out[i].image.width) + "x" + std::to_string(out[i].image.height) +
                                   " but its CameraInfo says " + std::to_string(info_of[i]->width) + "x" + std::to_string(info_of[i]->height));
  return out;
}

std::vector<std::pair<double, Eigen::Isometry3d>> BagReader::pose_messages() {
  const std::string type = require_topic(options_.pose_topic, {"nav_msgs/Odometry", "geometry_msgs/PoseWithCovarianceStamped", "geometry_msgs/PoseStamped"});
  std::vector<std::pair<double, Eigen::Isometry3d>> poses;
  for (const rosbag::MessageInstance& m : rosbag::View(bag_, rosbag::TopicQuery(options_.pose_topic))) {
    if (type == "nav_msgs/Odometry") {
      const auto msg = m.instantiate<nav_msgs::Odometry>();
      poses.emplace_back(msg->header.stamp.toSec(), from_pose_msg(msg->pose.pose));
    } else if (type == "geometry_msgs/PoseWithCovarianceStamped") {
      const auto msg = m.instantiate<geometry_msgs::PoseWithCovarianceStamped>();
      poses.emplace_back(msg->header.stamp.toSec(), from_pose_msg(msg->pose.pose));
    } else {
      const auto msg = m.instantiate<geometry_msgs::PoseStamped>();
      poses.emplace_back(msg->header.stamp.toSec(), from_pose_msg(msg->pose));
    }
  }
  return poses;
}

void planar_pose(const Eigen::Isometry3d& pose, RawScan& scan) {
  scan.odometry_x = pose.translation().x();
  scan.odometry_y = pose.translation().y();
  scan.odometry_yaw = std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
}

}  // namespace

std::vector<std::pair<double, double>> parse_windows(const std::string& text, const std::string& origin) {
  std::vector<std::pair<double, double>> windows;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.find_first_not_of(" \t") == std::string::npos) continue;
    double a = 0, b = 0;
    char colon = 0;
    std::istringstream fields(item);
    std::string rest;
    if (!(fields >> a >> colon >> b) || colon != ':' || (fields >> rest) || !(a < b))
      throw InputError(origin, "scan window '" + item + "' is not 'start:end' with start before end (seconds of bag time)");
    windows.emplace_back(a, b);
  }
  return windows;
}

namespace {
std::vector<RawScan> read_bag(const std::filesystem::path& path, const BagImportOptions& options);
}

std::vector<RawScan> import_bag(const std::filesystem::path& path, const BagImportOptions& options) {
  // rosbag reports a cut or bit-flipped bag by whatever it meets (ROSLZ4_DATA_ERROR, "Time is
  // out of dual 32-bit range", a BagFormatException), a lying size by a failed allocation: all
  // of them are this file's fault, said in one line that names it.
  try {
    return read_bag(path, options);
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw InputError(path.string(), "is corrupt: a record claims more memory than the machine has");
  } catch (const std::exception& e) {
    throw InputError(path.string(), std::string("is corrupt or cut short: ") + one_line(e.what()));
  }
}

namespace {
std::vector<RawScan> read_bag(const std::filesystem::path& path, const BagImportOptions& options) {
  BagReader reader(path, options);
  // Every topic the options need is there and of a type read, before anything is read.
  const auto& l = options.layout;
  if (options.points == PointSource::Clouds) reader.require_topic(l.cloud_topic, {"sensor_msgs/PointCloud2"});
  else reader.require_topic(l.scan_topic, {"sensor_msgs/LaserScan"});
  if (options.images) {
    const std::string hint = "; set import.images = false to import without images";
    reader.require_topic(l.image_topic, {"sensor_msgs/CompressedImage", "sensor_msgs/Image"}, hint);
    reader.require_topic(l.camera_info_topic, {"sensor_msgs/CameraInfo"}, hint);
  }
  if (!options.pose_topic.empty())
    reader.require_topic(options.pose_topic, {"nav_msgs/Odometry", "geometry_msgs/PoseWithCovarianceStamped", "geometry_msgs/PoseStamped"});
  reader.load_tf();
  std::vector<SweepRecord> sweeps = options.points == PointSource::Clouds ? reader.sweeps_from_clouds() : reader.sweeps_from_lines();
  if (sweeps.empty()) throw InputError(reader.name(), "no sweeps in it");

  // Sweeps into scan poses: the given windows, or wherever the base has moved on.
  std::vector<std::vector<std::size_t>> groups;
  if (!options.windows.empty()) {
    groups.resize(options.windows.size());
    for (std::size_t i = 0; i < sweeps.size(); ++i)
      for (std::size_t w = 0; w < options.windows.size(); ++w)
        if (sweeps[i].start >= options.windows[w].first && sweeps[i].start <= options.windows[w].second) groups[w].push_back(i);
    for (std::size_t w = 0; w < groups.size(); ++w)
      if (groups[w].empty())
        throw InputError(reader.name(), "no sweep starts in the scan window " + std::to_string(options.windows[w].first) + ":" +
                                            std::to_string(options.windows[w].second));
  } else {
    for (std::size_t i = 0; i < sweeps.size(); ++i) {
      if (groups.empty() || (sweeps[groups.back().front()].fixed_from_base.translation() - sweeps[i].fixed_from_base.translation()).norm() >
                                options.split_distance)
        groups.emplace_back();
      groups.back().push_back(i);
    }
  }

  std::vector<ImageRecord> images = options.images ? reader.images() : std::vector<ImageRecord>{};
  std::vector<std::pair<double, Eigen::Isometry3d>> poses = options.pose_topic.empty() ? decltype(poses){} : reader.pose_messages();
  std::vector<RawScan> scans;
  std::size_t images_used = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& group = groups[g];
    const SweepRecord& first = sweeps[group.front()];
    RawScan scan;
    scan.index = std::int64_t(g);
    if (poses.empty()) {
      planar_pose(first.fixed_from_base, scan);
    } else {
      // The pose estimate nearest the first sweep (AMCL publishes rarely: the latest before it).
      const std::pair<double, Eigen::Isometry3d>* best = nullptr;
      for (const auto& p : poses)
        if (p.first <= first.start + options.max_stamp_offset) best = &p;
      if (!best)
        throw InputError(reader.name(), "no message on " + options.pose_topic + " before the scan pose at t=" + std::to_string(first.start));
      planar_pose(best->second, scan);
    }
    const Eigen::Isometry3d scan_from_fixed = first.fixed_from_base.inverse();
    for (std::size_t i : group) {
      RawSweep sweep = std::move(sweeps[i].sweep);
      sweep.base_from_sweep = scan_from_fixed * sweeps[i].fixed_from_base;
      scan.sweeps.push_back(std::move(sweep));
    }
    // Images taken while the base stood at one of this scan's sweeps (after its start, before the next).
    for (auto& image : images) {
      int sweep = -1;
      for (std::size_t k = 0; k < group.size(); ++k)
        if (image.stamp >= sweeps[group[k]].start) sweep = int(k);
      if (sweep < 0) continue;
      const std::size_t next = group[std::size_t(sweep)] + 1;
      if (next < sweeps.size() && image.stamp >= sweeps[next].start) continue;
      RawImage raw = image.image;
      raw.sweep = sweep;
      raw.base_from_camera = sweeps[group[std::size_t(sweep)]].fixed_from_base.inverse() * image.image.base_from_camera;
      scan.images.push_back(std::move(raw));
      ++images_used;
    }
    scans.push_back(std::move(scan));
  }
  if (images_used < images.size()) log().warn("{}: {} of {} images taken while no sweep was recorded: left out", reader.name(), images.size() - images_used, images.size());
  return scans;
}
}  // namespace

}  // namespace semap::bag
