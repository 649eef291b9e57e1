// semap-slam: the robot's trajectory over the drive from its 2D base laser and wheel odometry
// (Trevor, Rogers, Christensen III): wall lines by RANSAC in every scan, associated with line
// landmarks, and the whole trajectory optimised with them in a Ceres factor graph. Each 3D scan
// pose gets the optimised pose it was taken at, so semap-surfaces (and the octree) can use them.
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/image.hpp"
#include "semap/common/log.hpp"
#include "semap/common/plot.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/stage.hpp"
#include "slam.hpp"

namespace fs = std::filesystem;
namespace sl = semap::slam;

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "slam",
      "the drive's trajectory from base-laser wall lines and odometry, a Ceres factor graph over every pose (Trevor et al.)",
      {{"dataset", "dataset", "a dataset with path.h5 (base-laser scans and odometry along the drive)"}},
      {{"poses", "slam_poses", "HDF5: the optimised trajectory, each scan pose's map-from-scan, the line landmarks and their observations"},
       {"picture", "slam_picture", "PNG: top-down, the laser points placed with the optimised poses, walls, trajectory and odometry", false}},
      {choice_param("mode", "lines", {"lines", "odometry"}, "lines: the factor graph; odometry: the odometry alone (the baseline)"),
       real_param("line_distance", 0.03, "m", "RANSAC: a point this close to a line is its inlier", 0.001, 1.0),
       integer_param("line_iterations", 150, "iterations", "RANSAC pairs per line at most (fewer once 99 % sure)", 1, 1000000),
       integer_param("line_min_points", 25, "points", "a line needs this many collinear points in one run", 2, 100000),
       real_param("line_min_length", 0.4, "m", "and this length", 0.0, 100.0),
       real_param("line_max_gap", 0.15, "m", "a run of collinear points breaks at a gap this wide", 0.001, 10.0),
       integer_param("max_lines", 12, "lines", "per scan at most", 1, 1000),
       real_param("odometry_trans_sigma", 0.02, "m/m", "odometry's translation noise per metre driven", 1e-6, 1.0),
       real_param("odometry_rot_sigma", 0.02, "rad/rad", "odometry's rotation noise per radian turned", 1e-6, 1.0),
       real_param("odometry_rot_per_m", 0.01, "rad/m", "odometry's rotation noise per metre driven", 0.0, 1.0),
       real_param("line_angle_sigma_deg", 0.5, "deg", "a line measurement's angle noise", 0.001, 45.0),
       real_param("line_distance_sigma", 0.01, "m", "a line measurement's distance noise", 0.0001, 1.0),
       real_param("gate_angle_deg", 5.0, "deg", "a line matches a landmark this close in angle", 0.01, 90.0),
       real_param("gate_distance", 0.15, "m", "and this close in distance", 0.001, 10.0),
       real_param("gate_overlap", 0.5, "m", "and its segment within this of the part of the landmark seen so far", 0.0, 100.0),
       integer_param("optimise_every", 50, "samples", "a global solve of the whole graph after this many samples (and at the end)", 1, 1000000)}};
  return s;
}

struct PathData {
  std::vector<sl::Pose2d> odometry;
  std::vector<float> ranges;
  std::size_t beams = 0;
  double angle_min = 0, angle_increment = 0, range_max = 0;
  std::vector<std::int64_t> scan_sample;
  Eigen::Vector2d laser = Eigen::Vector2d::Zero();
};

PathData read_path(const fs::path& file) {
  const semap::H5File h5 = semap::H5File::open_read(file);
  semap::check_schema(h5, "laser_path");
  PathData d;
  const auto odometry = h5.read<double>("/odometry");
  for (std::size_t k = 0; k + 3 <= odometry.data.size(); k += 3) d.odometry.push_back({odometry.data[k], odometry.data[k + 1], odometry.data[k + 2]});
  const auto ranges = h5.read<float>("/ranges");
  d.ranges = ranges.data;
  d.beams = std::size_t(ranges.dim(1));
  d.angle_min = h5.real_attribute("/ranges", "angle_min_rad");
  d.angle_increment = h5.real_attribute("/ranges", "angle_increment_rad");
  d.range_max = h5.real_attribute("/ranges", "range_max_m");
  d.scan_sample = h5.read<std::int64_t>("/scan_sample").data;
  const auto laser = h5.read<double>("/laser_in_base").data;
  d.laser = {laser[0], laser[1]};
  if (d.odometry.empty()) throw semap::InputError(file.string(), "has no samples");
  for (const auto& o : d.odometry)
    if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.yaw)) throw semap::InputError(file.string(), "odometry is not finite");
  for (const auto s : d.scan_sample)
    if (s < 0 || std::size_t(s) >= d.odometry.size()) throw semap::InputError(file.string(), "scan_sample " + std::to_string(s) + " is not a sample");
  if (!std::isfinite(d.angle_min) || !std::isfinite(d.angle_increment) || !(d.range_max > 0))
    throw semap::InputError(file.string(), "the laser's angles or range are not valid");
  return d;
}

std::string scan_name(std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "scan_%03zu", i);
  return name;
}

semap::Image picture(const PathData& path, const std::vector<std::vector<Eigen::Vector2d>>& points, const sl::SlamResult& slam) {
  std::vector<Eigen::Vector2d> cloud;
  for (std::size_t k = 0; k < points.size(); k += 3)
    for (std::size_t i = 0; i < points[k].size(); i += 3) cloud.push_back(sl::to_map(slam.trajectory[k], points[k][i]));
  Eigen::AlignedBox2d box;
  for (const auto& p : slam.trajectory) box.extend(Eigen::Vector2d(p.x, p.y));
  for (const auto& p : path.odometry) box.extend(Eigen::Vector2d(p.x, p.y));
  for (const auto& q : cloud)
    if ((q - box.center()).norm() < 15) box.extend(q);  // the room, not a stray return through a door
  const double span = std::max(box.sizes().maxCoeff(), 0.1), scale = std::min(150.0, 900.0 / span);
  const int w = int(box.sizes().x() * scale) + 20, h = int(box.sizes().y() * scale) + 20;
  semap::Image image = semap::blank_image(w, h);
  auto px = [&](const Eigen::Vector2d& q) { return Eigen::Vector2d(10 + (q.x() - box.min().x()) * scale, h - 10 - (q.y() - box.min().y()) * scale); };
  for (const auto& q : cloud) {
    const auto p = px(q);
    semap::draw_dot(image, p.x(), p.y(), 1, 0xC0C0C0);
  }
  for (const auto& l : slam.landmarks) {
    if (l.observations < 3) continue;
    const Eigen::Vector2d n(std::cos(l.angle), std::sin(l.angle)), u(-n.y(), n.x());
    const auto a = px(l.distance * n + l.lo * u), b = px(l.distance * n + l.hi * u);
    semap::draw_line(image, a.x(), a.y(), b.x(), b.y(), 0x000000, 2);
  }
  for (std::size_t k = 1; k < path.odometry.size(); ++k) {
    const auto a = px({path.odometry[k - 1].x, path.odometry[k - 1].y}), b = px({path.odometry[k].x, path.odometry[k].y});
    semap::draw_line(image, a.x(), a.y(), b.x(), b.y(), 0x909090, 1);
  }
  for (std::size_t k = 1; k < slam.trajectory.size(); ++k) {
    const auto a = px({slam.trajectory[k - 1].x, slam.trajectory[k - 1].y}), b = px({slam.trajectory[k].x, slam.trajectory[k].y});
    semap::draw_line(image, a.x(), a.y(), b.x(), b.y(), semap::palette_colour(0), 2);
  }
  for (const auto s : path.scan_sample) {
    const auto a = px({slam.trajectory[std::size_t(s)].x, slam.trajectory[std::size_t(s)].y});
    semap::draw_circle(image, a.x(), a.y(), 5, semap::palette_colour(4), 2);
  }
  return image;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    const auto& c = ctx.config();
    auto& log = semap::log();
    const fs::path path_file = ctx.input("dataset") / "path.h5";
    if (!fs::is_regular_file(path_file)) throw semap::InputError(path_file.string(), "missing: the dataset has no drive (base laser and odometry)");
    const PathData path = read_path(path_file);
    sl::SlamParams p;
    p.odometry_trans_sigma = c.real("odometry_trans_sigma");
    p.odometry_rot_sigma = c.real("odometry_rot_sigma");
    p.odometry_rot_per_m = c.real("odometry_rot_per_m");
    p.line_angle_sigma = c.real("line_angle_sigma_deg") * M_PI / 180;
    p.line_distance_sigma = c.real("line_distance_sigma");
    p.gate_angle = c.real("gate_angle_deg") * M_PI / 180;
    p.gate_distance = c.real("gate_distance");
    p.gate_overlap = c.real("gate_overlap");
    p.optimise_every = int(c.integer("optimise_every"));
    sl::LineParams lp;
    lp.distance = c.real("line_distance");
    lp.iterations = int(c.integer("line_iterations"));
    lp.min_points = int(c.integer("line_min_points"));
    lp.min_length = c.real("line_min_length");
    lp.max_gap = c.real("line_max_gap");
    lp.max_lines = int(c.integer("max_lines"));

    const std::size_t m = path.odometry.size();
    std::vector<std::vector<Eigen::Vector2d>> points(m);
    std::vector<std::vector<sl::LineFeature>> features(m);
    tbb::parallel_for(std::size_t(0), m, [&](std::size_t k) {
      if (path.beams == 0) return;
      points[k] = sl::scan_points(path.ranges.data() + k * path.beams, path.beams, path.angle_min, path.angle_increment, path.range_max, path.laser);
      if (c.string("mode") == "lines") features[k] = sl::extract_lines(points[k], lp, ctx.seed() * 0x9E3779B97F4A7C15ull + k + 1);
    });
    std::size_t returns = 0, lines = 0;
    for (std::size_t k = 0; k < m; ++k) returns += points[k].size(), lines += features[k].size();
    std::string fallback;
    if (c.string("mode") == "odometry") fallback = "odometry alone (mode = odometry)";
    else if (returns == 0) fallback = "no base-laser returns in " + path_file.string() + ": odometry alone";
    else if (lines == 0) fallback = "no wall line in any base-laser scan: odometry alone";
    sl::SlamResult slam;
    if (fallback.empty()) {
      slam = sl::run_slam(path.odometry, features, p);
      if (!slam.solved) throw semap::InternalError("the factor graph did not solve: " + slam.report);
      log.info("{} samples, {} lines ({:.1f} per scan), {} landmarks ({} merged), {} observations, {} global solves; last: {}", m, lines,
               double(lines) / double(m), slam.landmarks.size(), slam.merged_landmarks, slam.observations.size(), slam.global_solves, slam.report);
    } else {
      log.warn("{}", fallback);
      slam.trajectory = path.odometry;
    }

    ctx.write_hdf5("poses", "slam_poses", 1, [&](semap::H5File& file) {
      std::vector<double> trajectory, map_from_scan, odometry_rows, line, segment;
      std::vector<std::int32_t> registered, observations, obs_sample, obs_landmark;
      std::string names;
      for (const auto& q : slam.trajectory) trajectory.insert(trajectory.end(), {q.x, q.y, q.yaw});
      for (std::size_t i = 0; i < path.scan_sample.size(); ++i) {
        const auto& q = slam.trajectory[std::size_t(path.scan_sample[i])];
        const auto& o = path.odometry[std::size_t(path.scan_sample[i])];
        for (const double v : semap::matrix_row_major(semap::planar_isometry(q.x, q.y, q.yaw))) map_from_scan.push_back(v);
        for (const double v : semap::matrix_row_major(semap::planar_isometry(o.x, o.y, o.yaw))) odometry_rows.push_back(v);
        registered.push_back(1);
        names += (i ? "," : "") + scan_name(i);
      }
      for (const auto& l : slam.landmarks) {
        const Eigen::Vector2d n(std::cos(l.angle), std::sin(l.angle)), u(-n.y(), n.x());
        const Eigen::Vector2d a = l.distance * n + l.lo * u, b = l.distance * n + l.hi * u;
        line.insert(line.end(), {l.angle, l.distance});
        segment.insert(segment.end(), {a.x(), a.y(), b.x(), b.y()});
        observations.push_back(l.observations);
      }
      for (const auto& o : slam.observations) obs_sample.push_back(std::int32_t(o.sample)), obs_landmark.push_back(std::int32_t(o.landmark));
      const std::uint64_t n = path.scan_sample.size(), landmarks = slam.landmarks.size();
      file.write("/trajectory", trajectory, {m, 3});
      file.write("/scan_sample", path.scan_sample, {n});
      file.write("/map_from_scan", map_from_scan, {n, 4, 4});
      file.set_attribute("/map_from_scan", "scans", names);
      file.write("/odometry", odometry_rows, {n, 4, 4});
      file.write("/registered", registered, {n});
      file.write("/landmarks/line", line, {landmarks, 2});
      file.write("/landmarks/segment", segment, {landmarks, 2, 2});
      file.write("/landmarks/observations", observations, {landmarks});
      file.write("/observations/sample", obs_sample, {obs_sample.size()});
      file.write("/observations/landmark", obs_landmark, {obs_landmark.size()});
      file.set_attribute("/", "mode", fallback.empty() ? std::string("lines") : std::string("odometry"));
      file.set_attribute("/", "fallback", fallback);
      file.set_attribute("/", "solver_report", slam.report);
      file.set_attribute("/", "global_solves", std::int64_t(slam.global_solves));
    });
    if (ctx.has_output("picture")) {
      const auto png = semap::encode_png(picture(path, points, slam));
      ctx.write_bytes("picture", std::string(png.begin(), png.end()), "slam_picture", 1);
    }
  });
}
