// semap-simulate: a kitchen and the PR2's recordings of it, with exact truth.
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "bag_layout.hpp"
#include "dataset_writer.hpp"
#include "episodes.hpp"
#include "kitchen.hpp"
#include "path.hpp"
#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/log.hpp"
#include "semap/common/memory.hpp"
#include "semap/common/progress.hpp"
#include "semap/common/stage.hpp"
#include "simulate_config.hpp"
#include "urdf_scene.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "simulate",
      "generated kitchen (from the seed) scanned by a simulated PR2: tilting laser, colour camera, odometry; exact "
      "truth",
      {{"scene", "urdf", "URDF or xacro scene (the IAS kitchen's ias_kitchen.urdf.xml); absent: a generated kitchen",
        false},
       {"poses", "scan_poses",
        "text: one scan pose per line, 'x y yaw_deg' in the world (# comments); absent: scan_poses chosen over the "
        "free floor",
        false}},
      {{"dataset", "dataset",
        "folder: scans/*.h5 (raw scans), truth.json, truth/*.h5 (labels), topdown.png, scene.urdf, parts.md[, "
        "notes.md]",
        true, false, OutputKind::Folder},
       {"bag", "ros_bag",
        "the scan poses as a ROS 1 bag, the topics a PR2 publishes (docs/import.md): tf, odometry, PointCloud2 sweeps, "
        "LaserScan lines, images",
        false}},
      semap::simulate::simulate_params()};
  return s;
}

// Scan poses a planner chose (the exploration loop), each where the robot fits: InputError
// naming the file and line otherwise.
std::vector<semap::simulate::Pose2> given_poses(const std::filesystem::path& path, const semap::simulate::Scene& scene, double clearance) {
  namespace sim = semap::simulate;
  std::ifstream in(path);
  if (!in) throw semap::InputError(path.string(), "cannot be read");
  const sim::FloorGrid grid = sim::floor_grid(scene);
  const auto fits = sim::clearance_mask(grid, clearance);
  std::vector<sim::Pose2> poses;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    sim::Pose2 pose;
    double yaw_deg = 0;
    if (!(fields >> pose.x)) continue;  // blank or comment
    std::string rest;
    if (!(fields >> pose.y >> yaw_deg) || (fields >> rest) || !std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(yaw_deg))
      throw semap::InputError(path.string(), "line " + std::to_string(number) + " is not 'x y yaw_deg'");
    pose.yaw = yaw_deg * M_PI / 180;
    if (!grid.holds(fits, {pose.x, pose.y}))
      throw semap::InputError(path.string(), "line " + std::to_string(number) + ": the robot does not fit at " + std::to_string(pose.x) + ", " +
                                                 std::to_string(pose.y) + " (within " + std::to_string(clearance) + " m of something, or outside the room)");
    poses.push_back(pose);
  }
  if (poses.empty()) throw semap::InputError(path.string(), "no scan pose in it");
  return poses;
}

std::string scan_name(int i) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "scan_%03d.h5", i);
  return buffer;
}

// One episode per front with a handle (its first handle): scan, pull, scan again, from a place
// the robot can stand and drive to; every front without one is listed with the reason.
struct EpisodePlan {
  std::int64_t limit = -1;
  double standoff = 0.75, view_distance = 1.3, clearance = 0.3;
  double tilt_min_deg = -65, tilt_max_deg = 45;
  int laser_lines = 90;
};

std::vector<semap::simulate::Episode> make_episodes(const semap::simulate::Scene& scene,
                                                    const std::vector<semap::simulate::TruthObject>& objects,
                                                    const semap::simulate::ScanParams& params,
                                                    const semap::simulate::PullParams& pull,
                                                    const Eigen::Isometry3d& calibration, const EpisodePlan& plan,
                                                    const semap::simulate::Pose2& start,
                                                    const std::vector<int>& object_of_link, std::uint64_t seed,
                                                    std::vector<semap::simulate::FrontNotOpened>& not_opened) {
  namespace sim = semap::simulate;
  std::vector<sim::Episode> episodes;
  sim::ScanParams one_sweep = params;
  one_sweep.laser.sweeps = 1;
  // Looking at a front, the robot tilts the laser over the furniture, not the ceiling.
  one_sweep.laser.tilt_min_deg = plan.tilt_min_deg;
  one_sweep.laser.tilt_max_deg = plan.tilt_max_deg;
  one_sweep.laser.tilt_lines = plan.laser_lines;
  const sim::FloorGrid grid = sim::floor_grid(scene);
  const auto fits = sim::clearance_mask(grid, plan.clearance);
  const auto reachable = sim::reachable_from(grid, fits, {start.x, start.y});
  std::map<std::string, int> joint_index;
  for (std::size_t j = 0; j < scene.joints.size(); ++j) joint_index.emplace(scene.joints[j].name, int(j));
  std::vector<bool> done(objects.size(), false), has_handle(objects.size(), false);
  const sim::RayCaster closed(scene);
  auto skip = [&](int front, const std::string& why) {
    if (!done[std::size_t(front)]) not_opened.push_back({front, why}), done[std::size_t(front)] = true;
  };
  for (std::size_t h = 0; h < objects.size(); ++h) {
    const auto& handle = objects[h];
    if (handle.type != sim::ObjectType::Handle || handle.parent < 0 || done[handle.parent]) continue;
    has_handle[std::size_t(handle.parent)] = true;
    const auto& front = objects[handle.parent];
    if (!front.joint) continue;
    if (plan.limit >= 0 && std::int64_t(episodes.size()) >= plan.limit) {
      skip(handle.parent, "the interaction limit (simulate.interactions = " + std::to_string(plan.limit) + ")");
      continue;
    }
    const int joint = joint_index.at(front.joint->name);
    const Eigen::Vector3d grasp = handle.pose.translation();
    const Eigen::Vector3d direction = sim::opening_direction(scene, joint, scene.joints[joint].child, grasp);
    const auto stand = sim::find_standpoint(grid, reachable, grasp, direction, plan.standoff);
    if (!stand) {
      semap::log().info("no place to stand in front of {}: no episode", front.id);
      skip(handle.parent, fmt::format("no place to stand: the robot fits nowhere it can drive to within 45 cm of "
                                      "{:.2f} m in front of its handle",
                                      plan.standoff));
      continue;
    }
    // The scans are taken from further back, on the same line to the handle, when there is room
    // (the robot returns there exactly: its own short steps, odometry error left out).
    const Eigen::Vector2d back = Eigen::Vector2d(stand->x - grasp.x(), stand->y - grasp.y()).normalized();
    const Eigen::Vector2d far =
        Eigen::Vector2d(stand->x, stand->y) + std::max(0.0, plan.view_distance - plan.standoff) * back;
    const sim::Pose2 view = grid.holds(fits, far) ? sim::Pose2{far.x(), far.y(), stand->yaw} : *stand;
    // A handle the robot cannot see (a dishwasher's rack behind its closed door) it cannot grasp.
    const Eigen::Vector3f eye(float(stand->x), float(stand->y), float(params.laser.mount.z()));
    const Eigen::Vector3f to_handle = grasp.cast<float>() - eye;
    sim::Hit hit;
    if (closed.cast(eye, to_handle.normalized(), 0.05f, to_handle.norm() + 0.05f, hit) &&
        hit.distance < to_handle.norm() - 0.03f) {
      const int in_the_way = object_of_link[hit.link];
      if (in_the_way != int(h) && in_the_way != handle.parent) {
        skip(handle.parent, "its handle is hidden behind " +
                                (in_the_way >= 0 ? objects[std::size_t(in_the_way)].id : scene.links[hit.link].name));
        continue;
      }
    }
    done[handle.parent] = true;
    sim::Episode e;
    e.front = handle.parent;
    e.handle = int(h);
    e.joint = front.joint->name;
    e.standpoint = view;
    const int index = int(episodes.size());
    e.before = sim::simulate_scan(closed, view, one_sweep, calibration, sim::stream_seed(seed, 0xe9, std::uint64_t(index), 0), 0);
    sim::Scene opened = scene;
    const auto result = sim::pull_with_algorithm1(opened, joint, grasp, direction, pull, sim::stream_seed(seed, 0xe9, std::uint64_t(index), 1));
    const sim::RayCaster open_caster(opened);
    e.after = sim::simulate_scan(open_caster, view, one_sweep, calibration, sim::stream_seed(seed, 0xe9, std::uint64_t(index), 2), 0);
    e.after.odometry = e.before.odometry;  // the robot has not moved: one pose estimate for both scans
    const Eigen::Isometry3d base_from_world = sim::to_isometry(view).inverse();
    for (const auto& p : result.trajectory) e.trajectory.push_back(base_from_world * p);
    e.opened_to = result.final_value;
    e.slipped = result.slipped;
    episodes.push_back(std::move(e));
  }
  for (std::size_t f = 0; f < objects.size(); ++f)
    if ((objects[f].type == sim::ObjectType::Drawer || objects[f].type == sim::ObjectType::Door) && !has_handle[f] &&
        !done[f])
      skip(int(f), "no handle to pull");
  std::sort(not_opened.begin(), not_opened.end(), [](const auto& a, const auto& b) { return a.front < b.front; });
  semap::log().info("{} interaction episodes; {} fronts not opened", episodes.size(), not_opened.size());
  return episodes;
}

// The scans as a bag (what the robot would have published), through a temporary file: rosbag
// writes to a path, the stage commits bytes.
void write_bag(semap::StageContext& ctx, const std::vector<semap::simulate::SimulatedScan>& scans, const semap::simulate::ScanParams& params,
               int first_index) {
  namespace sim = semap::simulate;
  std::vector<semap::RawScan> raws;
  semap::bag::LinesOfPoints lines;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    raws.push_back(sim::raw_scan_of(scans[i], params, int(i) + first_index));
    lines.emplace_back();
    for (const auto& sweep : scans[i].sweeps) lines.back().push_back(sweep.line);
  }
  const auto& laser = params.laser;
  semap::bag::LaserFan fan;
  fan.beams = laser.beams;
  fan.angle_min = -laser.fov_deg / 2 * M_PI / 180;
  fan.angle_increment = laser.beams > 1 ? laser.fov_deg / (laser.beams - 1) * M_PI / 180 : 0.0;
  fan.range_min = laser.min_range;
  fan.range_max = laser.max_range;
  fan.planar = laser.planar_fan;
  for (int line = 0; line < laser.tilt_lines; ++line)
    fan.tilt_rad.push_back((laser.tilt_lines > 1 ? laser.tilt_min_deg + (laser.tilt_max_deg - laser.tilt_min_deg) * line / (laser.tilt_lines - 1)
                                                 : laser.tilt_min_deg) * M_PI / 180);
  // Beside the target, so it is on the same disk; removed whatever happens.
  const std::filesystem::path path = ctx.output("bag").string() + ".writing-" + std::to_string(::getpid());
  struct Remove {
    std::filesystem::path p;
    ~Remove() { std::error_code ignored; std::filesystem::remove(p, ignored); }
  } remove{path};
  semap::bag::write_scan_bag(path, raws, lines, fan, semap::bag::BagLayout{});
  const std::string bytes = semap::read_file(path);
  semap::log().info("bag: {} scan poses, {:.1f} MB", raws.size(), double(bytes.size()) / 1e6);
  ctx.write_bytes("bag", bytes, "ros_bag", 1);
}

}  // namespace

// Every scan is held until the dataset is written: refuse a job that cannot fit before casting a
// ray. Per laser beam 48 bytes at most (point, truth link and line: 18, twice for the vectors'
// growth, and the raw scan's copy as it is written), per image pixel 3 bytes and the same
// again while it is encoded; every front's episode holds two one-sweep scans of its own.
void require_dataset_memory(const semap::simulate::ScanParams& params, std::size_t poses, const semap::simulate::Scene& scene,
                            const semap::Config& c) {
  const double beams = double(params.laser.beams) * params.laser.tilt_lines;
  const double images = params.images ? double(params.camera.pans_deg.size() * params.camera.tilts_deg.size()) : 0.0;
  const double per_pose = std::max(1, params.laser.sweeps) * (beams * 48 + images * params.camera.width * params.camera.height * 6);
  const double fronts = c.integer("interactions") < 0 ? double(scene.joints.size()) : double(c.integer("interactions"));
  const double episodes = 2 * fronts * double(params.laser.beams) * double(c.integer("episode_laser_lines")) * 48;
  const double bytes = double(poses) * per_pose + episodes;
  semap::require_memory(std::uint64_t(std::min(bytes, 1.8e19)), "config",
                        fmt::format("simulating {} scan poses of {} sweeps of {} x {} beams", poses, params.laser.sweeps, params.laser.tilt_lines,
                                    params.laser.beams),
                        "fewer poses, lines or beams need proportionally less");
}

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace sim = semap::simulate;
    const auto& c = ctx.config();
    if (c.real("laser_tilt_min_deg") > c.real("laser_tilt_max_deg"))
      throw semap::InputError("config", "simulate.laser_tilt_min_deg is above simulate.laser_tilt_max_deg");
    const sim::ScanParams params = sim::scan_params(c);
    const int first_index = int(c.integer("first_scan_index"));
    std::string urdf;
    std::vector<sim::SkippedVisual> skipped;
    const sim::Scene scene = sim::scene_from_config(
        c, ctx.has_input("scene") ? std::optional<std::filesystem::path>(ctx.input("scene")) : std::nullopt, ctx.seed(),
        &urdf, &skipped);
    const sim::RayCaster caster(scene);
    const auto poses = ctx.has_input("poses") ? given_poses(ctx.input("poses"), scene, c.real("clearance"))
                                              : sim::choose_scan_poses(scene, int(c.integer("scan_poses")), c.real("clearance"),
                                                                       semap::simulate::stream_seed(ctx.seed(), 0x9053));
    if (poses.empty()) throw semap::InputError("config", "no free floor for a scan pose (room too small or clearance too large)");
    require_dataset_memory(params, poses.size(), scene, c);
    semap::log().info("scene {}: {} links, {} joints, {} triangles; {} scan poses", scene.name, scene.links.size(), scene.joints.size(),
                      caster.triangle_count(), poses.size());
    const auto calibration = sim::calibration_error(params.camera.calibration_error_px, params.camera.fx, ctx.seed());
    std::vector<sim::SimulatedScan> scans;
    {
      semap::Progress progress("simulate", poses.size());
      for (std::size_t i = 0; i < poses.size(); ++i) {
        scans.push_back(sim::simulate_scan(caster, poses[i], params, calibration, ctx.seed(), int(i) + first_index));
        progress.advance();
      }
    }
    std::size_t points = 0;
    for (const auto& s : scans)
      for (const auto& w : s.sweeps) points += w.points.size();
    semap::log().info("{} points in {} scans ({:.0f} per pose), {} images", points, scans.size(), double(points) / double(scans.size()),
                      scans.front().images.size() * scans.size());

    sim::DatasetInfo info;
    info.scene = &scene;
    info.objects = sim::truth_objects(scene);
    info.object_of_link = sim::object_of_link(scene);
    info.params = params;

    sim::PullParams pull;
    pull.position_sigma = c.real("gripper_sigma");
    pull.slip_probability = c.real("slip_probability");
    pull.error_threshold = c.real("pull_error_threshold");
    sim::DrivenPath drive;
    const sim::PathParams path_params = sim::path_params(c);
    if (c.boolean("drive")) {
      drive = sim::drive_through(scene, caster, poses, path_params, ctx.seed());
      semap::log().info("drove through the scan poses: {} base-laser scans", drive.samples.size());
    }
    EpisodePlan plan;
    plan.limit = c.integer("interactions");
    plan.standoff = c.real("standoff");
    plan.view_distance = c.real("view_distance");
    plan.clearance = c.real("standpoint_clearance");
    plan.tilt_min_deg = c.real("episode_tilt_min_deg");
    plan.tilt_max_deg = c.real("episode_tilt_max_deg");
    plan.laser_lines = int(c.integer("episode_laser_lines"));
    std::vector<sim::FrontNotOpened> not_opened;
    const auto episodes = make_episodes(scene, info.objects, params, pull, calibration, plan, poses.front(),
                                        info.object_of_link, ctx.seed(), not_opened);
    ctx.write_directory("dataset", "dataset", 1, [&](const std::filesystem::path& dir) {
      std::filesystem::create_directories(dir / "scans");
      std::filesystem::create_directories(dir / "truth");
      const auto raw = ctx.provenance("raw_scan", 1);
      const auto truth = ctx.provenance("scan_truth", 1);
      // HDF5 is not thread-safe: files are written one after the other.
      for (std::size_t i = 0; i < scans.size(); ++i) {
        sim::write_raw_scan(dir / "scans" / scan_name(int(i) + first_index), sim::raw_scan_of(scans[i], params, int(i) + first_index), raw);
        sim::write_scan_truth(dir / "truth" / scan_name(int(i) + first_index), scans[i], info.object_of_link, int(i) + first_index, truth);
      }
      const auto trajectory = ctx.provenance("gripper_trajectory", 1);
      for (std::size_t i = 0; i < episodes.size(); ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "%03zu", i);
        const auto folder = dir / "interactions" / name;
        std::filesystem::create_directories(folder);
        std::filesystem::create_directories(dir / "truth" / "interactions");
        sim::write_raw_scan(folder / "before.h5", sim::raw_scan_of(episodes[i].before, params, int(i)), raw);
        sim::write_raw_scan(folder / "after.h5", sim::raw_scan_of(episodes[i].after, params, int(i)), raw);
        sim::write_trajectory(folder / "trajectory.h5", episodes[i], trajectory);
        sim::write_scan_truth(dir / "truth" / "interactions" / (std::string(name) + "_before.h5"), episodes[i].before, info.object_of_link, int(i), truth);
        sim::write_scan_truth(dir / "truth" / "interactions" / (std::string(name) + "_after.h5"), episodes[i].after, info.object_of_link, int(i), truth);
      }
      if (!drive.samples.empty())
        sim::write_path(dir / "path.h5", dir / "truth" / "path.h5", drive, path_params, ctx.provenance("laser_path", 1),
                        ctx.provenance("path_truth", 1));
      sim::write_truth_json(dir / "truth.json", info, scans, episodes, not_opened, skipped);
      sim::write_parts_table(dir / "parts.md", scene, info);
      if (!skipped.empty() || !not_opened.empty()) sim::write_notes(dir / "notes.md", info, skipped, not_opened);
      sim::write_topdown(dir / "topdown.png", caster, scene, scans, drive);
      // The scene as URDF: a URDF scene's expansion, a generated kitchen written out (it runs
      // through pipelines/urdf_scene.toml as any lab's model).
      std::vector<std::pair<std::string, std::string>> meshes;
      semap::write_file_atomically(dir / "scene.urdf", urdf.empty() ? sim::scene_to_urdf(scene, &meshes) : urdf);
      for (const auto& [file, text] : meshes) {
        std::filesystem::create_directories((dir / file).parent_path());
        semap::write_file_atomically(dir / file, text);
      }
    });
    if (ctx.has_output("bag")) write_bag(ctx, scans, params, first_index);
  });
}
