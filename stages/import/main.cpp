// semap-import: real recordings into semap datasets. A ROS 1 bag (tilting-laser clouds or
// LaserScan lines through the tilt joint's tf, images with CameraInfo, the base's pose from tf
// or an odometry / AMCL topic) or a folder of PCD scans with a poses file becomes a dataset
// folder of raw scans exactly as semap-simulate writes them.
#include <cstdio>

#include "bag_import.hpp"
#include "pcd_import.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/stage.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const semap::bag::BagLayout layout;
  static const StageSpec s{
      "import",
      "a ROS 1 bag or a folder of PCD scans with a poses file, as a dataset of raw scans (the simulator's format)",
      {{"bag", "ros_bag", "a ROS 1 bag: PointCloud2 or LaserScan sweeps, tf, images with CameraInfo, odometry", false},
       {"clouds", "pcd_folder", "a folder of PCD scans (one scan pose each, in file-name order; <stem>.png beside one is its image), or one PCD file", false},
       {"poses", "poses_file", "with clouds: TUM lines 't x y z qx qy qz qw' or a 4x4 per scan (world from cloud); absent: every scan at the origin", false}},
      {{"dataset", "dataset", "folder: scans/scan_NNN.h5 (raw scans)", true, false, OutputKind::Folder}},
      {choice_param("points", "clouds", {"clouds", "laser_scans"},
                    "bags: assembled sweeps from PointCloud2 messages, or LaserScan lines assembled through the tilt joint's tf"),
       bool_param("images", true, "bags: import the colour images (an image topic and its CameraInfo are then required)"),
       choice_param("fixed_frame", layout.fixed_frame, {}, "bags: odometry's frame (the turns between sweeps; the pose estimate without pose_topic)"),
       choice_param("base_frame", layout.base_frame, {}, "bags: the robot's base (x forward, z up, floor at z = 0)"),
       choice_param("laser_mount_frame", layout.laser_mount_frame, {}, "bags: the frame whose origin is the laser's centre (free-space rays start there)"),
       choice_param("cloud_topic", layout.cloud_topic, {}, "bags: sensor_msgs/PointCloud2, one sweep each"),
       choice_param("scan_topic", layout.scan_topic, {}, "bags: sensor_msgs/LaserScan, one tilt line each"),
       choice_param("image_topic", layout.image_topic, {}, "bags: sensor_msgs/CompressedImage or sensor_msgs/Image"),
       choice_param("camera_info_topic", layout.camera_info_topic, {}, "bags: sensor_msgs/CameraInfo of the images"),
       choice_param("pose_topic", "", {}, "bags: nav_msgs/Odometry, geometry_msgs/PoseWithCovarianceStamped (AMCL) or PoseStamped for the scan pose estimate; empty: tf"),
       choice_param("scan_windows", "", {}, "bags: 'start:end, ...' seconds of bag time, one scan pose each; empty: a new scan pose where the base moved"),
       real_param("split_distance", 0.1, "m", "bags: sweeps further apart than this are different scan poses", 0.001, 100.0),
       real_param("sweep_gap", 1.0, "s", "bags: a pause this long between LaserScan lines ends a sweep", 0.001, 3600.0),
       real_param("max_stamp_offset", 0.1, "s", "bags: an image and its CameraInfo, a pose message and its sweep, this close in time", 0.0, 3600.0),
       bool_param("projection_matrix", false, "bags: intrinsics from CameraInfo's P (rectified images) instead of K"),
       off_or_at_least(real_param("camera_fx", 0.0, "px", "clouds: focal length of the images beside the clouds (0: none given)", 0.0, 1e6), 1.0,
                       "a focal length under a pixel puts a whole field of view into one pixel"),
       real_param("camera_fy", 0.0, "px", "clouds: focal length, vertical", 0.0, 1e6),
       real_param("camera_cx", 0.0, "px", "clouds: principal point", -1e6, 1e6),
       real_param("camera_cy", 0.0, "px", "clouds: principal point, vertical", -1e6, 1e6),
       bool_param("image_from_organized", true, "clouds: an organized coloured cloud without an image gives its own, intrinsics fitted to its points")}};
  return s;
}

std::string scan_name(std::size_t i) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "scan_%03zu.h5", i);
  return buffer;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    const auto& c = ctx.config();
    if (ctx.has_input("bag") == ctx.has_input("clouds")) throw semap::InputError("--in", "give one of bag=FILE or clouds=DIR");
    std::vector<semap::RawScan> scans;
    if (ctx.has_input("bag")) {
      if (ctx.has_input("poses")) throw semap::InputError("--in", "poses= goes with clouds=; a bag's poses come from its tf or pose_topic");
      semap::bag::BagImportOptions options;
      auto& l = options.layout;
      l.fixed_frame = c.string("fixed_frame");
      l.base_frame = c.string("base_frame");
      l.laser_mount_frame = c.string("laser_mount_frame");
      l.cloud_topic = c.string("cloud_topic");
      l.scan_topic = c.string("scan_topic");
      l.image_topic = c.string("image_topic");
      l.camera_info_topic = c.string("camera_info_topic");
      options.points = c.string("points") == "clouds" ? semap::bag::PointSource::Clouds : semap::bag::PointSource::LaserScans;
      options.images = c.boolean("images");
      options.pose_topic = c.string("pose_topic");
      options.split_distance = c.real("split_distance");
      options.sweep_gap = c.real("sweep_gap");
      options.max_stamp_offset = c.real("max_stamp_offset");
      options.projection_matrix = c.boolean("projection_matrix");
      options.windows = semap::bag::parse_windows(c.string("scan_windows"), "import.scan_windows");
      // Held until the bag is read: a corrupt one is one line naming it, not its progress first.
      semap::hold_log();
      scans = semap::bag::import_bag(ctx.input("bag"), options);
      semap::release_log();
    } else {
      // One PCD file is a single-scan dataset; a folder, one scan per file.
      const auto files = std::filesystem::is_regular_file(ctx.input("clouds")) ? std::vector<std::filesystem::path>{ctx.input("clouds")}
                                                                             : ctx.folder_files("clouds", "", ".pcd");
      std::vector<Eigen::Isometry3d> poses(files.size(), Eigen::Isometry3d::Identity());
      if (ctx.has_input("poses")) poses = semap::pcd_import::read_poses_file(ctx.input("poses"), files.size());
      semap::pcd_import::CameraOptions camera;
      camera.fx = c.real("camera_fx");
      camera.fy = c.real("camera_fy");
      camera.cx = c.real("camera_cx");
      camera.cy = c.real("camera_cy");
      camera.image_from_organized = c.boolean("image_from_organized");
      for (std::size_t i = 0; i < files.size(); ++i) scans.push_back(semap::pcd_import::raw_scan_from_cloud(files[i], poses[i], std::int64_t(i), camera));
    }
    std::size_t points = 0, images = 0, sweeps = 0;
    for (const auto& s : scans) {
      points += s.point_count();
      images += s.images.size();
      sweeps += s.sweeps.size();
    }
    semap::log().info("{} scan poses, {} sweeps, {} points, {} images", scans.size(), sweeps, points, images);
    ctx.write_directory("dataset", "dataset", 1, [&](const std::filesystem::path& dir) {
      std::filesystem::create_directories(dir / "scans");
      const auto provenance = ctx.provenance("raw_scan", 1);
      for (std::size_t i = 0; i < scans.size(); ++i) {
        semap::H5File file = semap::H5File::create(dir / "scans" / scan_name(i));
        semap::write_raw_scan(file, scans[i]);
        semap::write_provenance(file, provenance);
        file.close();
      }
    });
  });
}
