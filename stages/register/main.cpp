// semap-register: poses of a dataset's scans (or of a folder of scans with initial guesses) in
// one map frame, by the method of `register.method`, and the registered cloud.
#include <toml++/toml.h>

#include <chrono>
#include <cmath>

#include "register.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/provenance.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/stage.hpp"

namespace {

namespace fs = std::filesystem;
namespace reg = semap::register_scans;

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "register",
      "register scans into one map frame: the sweeps of each pose, each scan to the map, then a pose graph over all "
      "pairs",
      {{"clouds", "preprocessed_scans",
        "folder of preprocessed scans (normals, curvature): scan_NNN.pcd of a dataset, or any *.pcd"},
       {"dataset", "dataset", "the dataset folder: scans/scan_NNN.h5 give each scan's odometry", false},
       {"initial", "initial_guesses",
        "initial map-from-scan per scan name: TOML (tables with translation and rotation = [axis, angle]), or an HDF5 "
        "of semap-slam's or semap-register's poses",
        false}},
      {{"poses", "poses", "HDF5: map-from-scan per scan, the per-scan and per-pair results and the pose graph's"},
       {"cloud", "registered_cloud", "PCD: every registered scan in the map frame, one point per map voxel"}},
      {choice_param("method", "planar_icp", reg::method_names(),
                    "pairwise method: planar_icp (x, y, yaw; the paper's), icp, point_to_plane, gicp (PCL's, 6-DoF)"),
       real_param("start_distance", 1.5, "m",
                  "correspondence distance of the first iterations (about three times the odometry error)", 0.01, 10.0),
       real_param("overlap_radius", 0.10, "m", "final correspondence distance (the paper's r)", 0.005, 5.0),
       real_param("height_band", 0.05, "m",
                  "planar ICP: largest |dz| of a correspondence (the paper: 0.01 at full resolution)", 0.0001, 1.0),
       real_param("curvature_band", 1.0, "",
                  "planar ICP: largest |dcurvature| of a correspondence; 1 = no band (the paper: 0.01)", 0.0, 1.0),
       real_param("max_normal_angle_deg", 180.0, "deg",
                  "planar ICP: largest angle between a correspondence's normals; 180 = no test", 0.0, 180.0),
       real_param("min_constraint_ratio", 0.0, "",
                  "planar ICP: a horizontal direction the correspondences' normals support less than this share of the "
                  "best one keeps its guess (walls along one direction only); 0 = off",
                  0.0, 1.0),
       integer_param("max_iterations", 100, "iterations", "per pair", 1, 10000),
       real_param("min_fitness", 0.2, "",
                  "a pair converged only if this share of its source ends within overlap_radius", 0.0, 1.0),
       off_or_at_least(real_param("registration_voxel", 0.07, "m",
                                  "scans are registered sampled to one point per voxel; 0 = full scans", 0.0, 1.0),
                       0.001, "a laser's range noise is millimetres: a finer grid is the full scan, only slower"),
       real_param("map_voxel", 0.03, "m", "the output map keeps one point per voxel of this size", 0.001, 1.0),
       choice_param(
           "map_point", "first", {"first", "mean"},
           "a map voxel's point: the first scan's point, or the mean of the points it received (the sweeps and "
           "poses average their range noise, and surfaces' edges move in: docs/registration.md)"),
       bool_param("local_step", true, "align the sweeps of each pose to each other before the pose is registered"),
       bool_param("pose_graph", true, "after scan to map, align overlapping pairs and solve a pose graph (Ceres)"),
       real_param("min_overlap", 0.3, "", "share of 25 cm cells two scans must share to be aligned as a pair", 0.0,
                  1.0),
       integer_param("max_pairs_per_scan", 4, "pairs", "earlier scans each scan is aligned with, best overlap first", 0,
                     1000),
       real_param("odometry_sigma_xy", 0.05, "m", "error of each odometry pose per axis (pose graph, plausibility)",
                  0.0, 10.0),
       real_param("odometry_sigma_yaw_deg", 2.0, "deg", "error of each odometry heading (pose graph, plausibility)",
                  0.0, 180.0),
       real_param("max_correction_sigmas", 4.0, "",
                  "a scan moved further from its guess than this many odometry errors did not converge; 0 = no check",
                  0.0, 100.0),
       real_param("pair_sigma_xy", 0.01, "m", "pose graph: error of a converged pair per axis", 0.0001, 1.0),
       real_param("pair_sigma_yaw_deg", 0.2, "deg", "pose graph: error of a converged pair's heading", 0.001, 45.0)}};
  return s;
}

// [scan name] translation = [x, y, z], rotation = [axis x, y, z, angle in rad]; both optional.
std::map<std::string, Eigen::Isometry3d> read_initial_guesses(const fs::path& file) {
  toml::table root;
  try {
    root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw semap::InputError(file.string(), std::string(e.description()) + " at line " + std::to_string(e.source().begin.line));
  }
  std::map<std::string, Eigen::Isometry3d> guesses;
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    const toml::table* table = node.as_table();
    if (!table) throw semap::InputError(file.string(), name + " is not a table [" + name + "]");
    auto numbers = [&](const char* field, std::size_t count) {
      std::vector<double> out;
      const toml::node* value = table->get(field);
      if (!value) return out;
      const toml::array* array = value->as_array();
      if (!array || array->size() != count) throw semap::InputError(file.string(), name + "." + field + " must be " + std::to_string(count) + " numbers");
      for (const auto& v : *array) {
        const auto number = v.value<double>();
        if (!number || !std::isfinite(*number)) throw semap::InputError(file.string(), name + "." + field + " must be finite numbers");
        out.push_back(*number);
      }
      return out;
    };
    for (const auto& [field, value] : *table)
      if (field.str() != "translation" && field.str() != "rotation") throw semap::InputError(file.string(), "unknown key " + name + "." + std::string(field.str()));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    if (const auto t = numbers("translation", 3); !t.empty()) pose.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    semap::check_position(pose.translation(), file.string(), name + ".translation");
    if (const auto r = numbers("rotation", 4); !r.empty()) {
      const Eigen::Vector3d axis(r[0], r[1], r[2]);
      if (axis.norm() < 1e-9) throw semap::InputError(file.string(), name + ".rotation has a zero axis");
      pose.linear() = Eigen::AngleAxisd(r[3], axis.normalized()).toRotationMatrix();
    }
    guesses[name] = pose;
  }
  return guesses;
}

void check_scan(const semap::PointCloud& cloud, const fs::path& path) {
  if (!cloud.has_normals()) throw semap::InputError(path.string(), "has no normals (run semap-preprocess first)");
  std::size_t finite = 0;
  for (const auto& p : cloud.points) finite += p.allFinite();
  if (finite < 3) throw semap::InputError(path.string(), "has " + std::to_string(finite) + " finite points; a scan to register needs some");
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    const auto& c = ctx.config();
    reg::RegisterParams params;
    params.pairwise.method = reg::parse_method(c.string("method"));
    params.pairwise.icp.start_distance = std::max(c.real("start_distance"), c.real("overlap_radius"));
    params.pairwise.icp.overlap_radius = c.real("overlap_radius");
    params.pairwise.icp.height_band = c.real("height_band");
    params.pairwise.icp.curvature_band = c.real("curvature_band");
    params.pairwise.icp.max_normal_angle_deg = c.real("max_normal_angle_deg");
    params.pairwise.icp.min_constraint_ratio = c.real("min_constraint_ratio");
    params.pairwise.icp.max_iterations = int(c.integer("max_iterations"));
    params.pairwise.min_fitness = c.real("min_fitness");
    params.registration_voxel = c.real("registration_voxel");
    params.map_voxel = c.real("map_voxel");
    params.map_point_mean = c.string("map_point") == "mean";
    params.local_step = c.boolean("local_step");
    params.pose_graph = c.boolean("pose_graph");
    params.min_overlap = c.real("min_overlap");
    params.max_pairs_per_scan = int(c.integer("max_pairs_per_scan"));
    params.odometry_sigma_xy = c.real("odometry_sigma_xy");
    params.odometry_sigma_yaw_deg = c.real("odometry_sigma_yaw_deg");
    params.max_correction_sigmas = c.real("max_correction_sigmas");
    params.pair_sigma_xy = c.real("pair_sigma_xy");
    params.pair_sigma_yaw_deg = c.real("pair_sigma_yaw_deg");

    // The scans: a dataset's raw scans name the clouds and give odometry; without a dataset
    // every cloud of the folder is a scan, starting from its initial guess or the identity.
    std::vector<std::string> names;
    std::vector<fs::path> cloud_files;
    std::vector<Eigen::Isometry3d> odometry;
    if (ctx.has_input("dataset")) {
      for (const auto& path : ctx.folder_files("dataset", "scans", ".h5")) {
        const fs::path cloud = ctx.input("clouds") / (path.stem().string() + ".pcd");
        if (!fs::is_regular_file(cloud)) throw semap::InputError(cloud.string(), "no preprocessed cloud for raw scan " + path.filename().string());
        const semap::RawScan scan = semap::read_raw_scan(path);
        if (!std::isfinite(scan.odometry_x) || !std::isfinite(scan.odometry_y) || !std::isfinite(scan.odometry_yaw))
          throw semap::InputError(path.string(), "odometry is not finite");
        names.push_back(path.stem().string());
        cloud_files.push_back(cloud);
        odometry.push_back(semap::planar_isometry(scan.odometry_x, scan.odometry_y, scan.odometry_yaw));
      }
    } else {
      cloud_files = ctx.folder_files("clouds", "", ".pcd");
      for (const auto& f : cloud_files) names.push_back(f.stem().string());
      odometry.assign(cloud_files.size(), Eigen::Isometry3d::Identity());
    }
    if (ctx.has_input("initial")) {
      // An HDF5 file is a trajectory (semap-slam's, as a robot localised on the drive would guess).
      std::map<std::string, Eigen::Isometry3d> guesses;
      if (semap::is_hdf5_path(ctx.input("initial"))) {
        const auto given = semap::read_scan_poses(ctx.input("initial"));
        for (std::size_t i = 0; i < given.names.size(); ++i) guesses[given.names[i]] = given.map_from_scan[i];
      } else {
        guesses = read_initial_guesses(ctx.input("initial"));
      }
      for (const auto& [name, pose] : guesses) {
        const auto it = std::find(names.begin(), names.end(), name);
        if (it == names.end()) throw semap::InputError(ctx.input("initial").string(), "names scan " + name + ", which is not among the clouds");
        odometry[std::size_t(it - names.begin())] = pose;
      }
    }
    const auto read_start = std::chrono::steady_clock::now();
    std::vector<semap::PointCloud> scans;
    for (const auto& f : cloud_files) {
      scans.push_back(semap::read_pcd(f));
      check_scan(scans.back(), f);
    }

    const double read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
    const reg::Registration result = reg::register_poses(scans, odometry, params);
    std::size_t failed = 0;
    for (std::size_t i = 0; i < result.scans.size(); ++i) {
      const auto& r = result.scans[i];
      const Eigen::Isometry3d moved = odometry[i].inverse() * r.map_from_scan;
      semap::log().info("{}: {}/{} sweeps aligned (largest turn correction {:.2f} deg); to map {} after {} iterations, fitness {:.2f}, "
                        "rmse {:.4f} m; moved {:.3f} m, {:.2f} deg from its guess",
                        names[i], r.local.aligned + (r.local.sweeps > 0), r.local.sweeps, r.local.largest_correction_deg,
                        r.to_map.converged ? "converged" : "NOT converged", r.to_map.iterations, r.to_map.fitness, r.to_map.inlier_rmse,
                        moved.translation().norm(), std::abs(Eigen::AngleAxisd(moved.linear()).angle()) * 180 / M_PI);
      failed += !r.registered;
    }
    std::size_t pairs_converged = 0, loops = 0;
    for (const auto& p : result.pairs) {
      pairs_converged += p.result.converged;
      loops += p.loop && p.result.converged;
      if (!p.result.converged)
        semap::log().warn("pair {} - {} (overlap {:.2f}) did not converge: fitness {:.2f}", names[p.target], names[p.source], p.overlap,
                          p.result.fitness);
    }
    if (params.pose_graph)
      semap::log().info("pose graph: {} of {} pairs converged ({} loop closures); {}", pairs_converged, result.pairs.size(), loops,
                        result.graph.message);
    std::string timing;
    for (const auto& [step, seconds] : result.seconds) timing += fmt::format(" {} {:.2f} s", step, seconds);
    semap::log().info("reading {:.2f} s;{}", read_seconds, timing);
    if (failed)
      semap::log().warn("{} of {} scans did not register; they keep their guess and are left out of the map", failed, result.scans.size());

    ctx.write_hdf5("poses", "poses", 2, [&](semap::H5File& file) {
      const std::uint64_t n = result.scans.size(), m = result.pairs.size();
      std::vector<double> poses, odom, rmse, fitness, correction;
      std::vector<std::int32_t> converged, registered, iterations, order, sweeps, aligned;
      for (std::size_t i = 0; i < n; ++i) {
        const auto& r = result.scans[i];
        const auto p = semap::matrix_row_major(r.map_from_scan);
        poses.insert(poses.end(), p.begin(), p.end());
        const auto o = semap::matrix_row_major(odometry[i]);
        odom.insert(odom.end(), o.begin(), o.end());
        registered.push_back(r.registered);
        converged.push_back(r.to_map.converged);
        iterations.push_back(r.to_map.iterations);
        order.push_back(r.to_map_order);
        fitness.push_back(r.to_map.fitness);
        rmse.push_back(r.to_map.inlier_rmse);
        sweeps.push_back(std::int32_t(r.local.sweeps));
        aligned.push_back(std::int32_t(r.local.aligned));
        correction.push_back(r.local.largest_correction_deg);
      }
      file.write<double>("/map_from_scan", poses, {n, 4, 4});
      file.write<double>("/odometry", odom, {n, 4, 4});
      file.write<std::int32_t>("/registered", registered, {n});
      file.write<std::int32_t>("/to_map/converged", converged, {n});
      file.write<std::int32_t>("/to_map/iterations", iterations, {n});
      file.write<std::int32_t>("/to_map/order", order, {n});
      file.write<double>("/to_map/fitness", fitness, {n});
      file.write<double>("/to_map/rmse", rmse, {n});
      file.write<std::int32_t>("/local/sweeps", sweeps, {n});
      file.write<std::int32_t>("/local/aligned", aligned, {n});
      file.write<double>("/local/largest_correction_deg", correction, {n});
      // Each aligned sweep's correction (the images taken during a sweep are placed by it).
      std::vector<std::int32_t> corrected_scan, corrected_sweep;
      std::vector<double> scan_from_sweep;
      for (std::size_t i = 0; i < n; ++i)
        for (const auto& [sweep, correction_of_sweep] : result.scans[i].local.scan_from_sweep) {
          corrected_scan.push_back(std::int32_t(i));
          corrected_sweep.push_back(std::int32_t(sweep));
          const auto rows = semap::matrix_row_major(correction_of_sweep);
          scan_from_sweep.insert(scan_from_sweep.end(), rows.begin(), rows.end());
        }
      const std::uint64_t corrected = corrected_scan.size();
      file.write<std::int32_t>("/local/corrected_scan", corrected_scan, {corrected});
      file.write<std::int32_t>("/local/corrected_sweep", corrected_sweep, {corrected});
      file.write<double>("/local/scan_from_sweep", scan_from_sweep, {corrected, 4, 4});
      std::vector<std::int32_t> target, source, loop, pair_converged, pair_iterations;
      std::vector<double> overlap, pair_fitness, pair_rmse, relative;
      for (const auto& p : result.pairs) {
        target.push_back(std::int32_t(p.target));
        source.push_back(std::int32_t(p.source));
        loop.push_back(p.loop);
        pair_converged.push_back(p.result.converged);
        pair_iterations.push_back(p.result.iterations);
        overlap.push_back(p.overlap);
        pair_fitness.push_back(p.result.fitness);
        pair_rmse.push_back(p.result.inlier_rmse);
        const auto t = semap::matrix_row_major(p.result.target_from_source);
        relative.insert(relative.end(), t.begin(), t.end());
      }
      file.write<std::int32_t>("/pairs/target", target, {m});
      file.write<std::int32_t>("/pairs/source", source, {m});
      file.write<std::int32_t>("/pairs/loop", loop, {m});
      file.write<std::int32_t>("/pairs/converged", pair_converged, {m});
      file.write<std::int32_t>("/pairs/iterations", pair_iterations, {m});
      file.write<double>("/pairs/overlap", overlap, {m});
      file.write<double>("/pairs/fitness", pair_fitness, {m});
      file.write<double>("/pairs/rmse", pair_rmse, {m});
      file.write<double>("/pairs/target_from_source", relative, {m, 4, 4});
      std::string joined;
      for (const auto& name : names) joined += (joined.empty() ? "" : ",") + name;
      file.set_attribute("/map_from_scan", "scans", joined);
      file.set_attribute("/", "method", c.string("method"));
      file.set_attribute("/", "pose_graph", params.pose_graph ? std::string(result.graph.solved ? "solved" : "not solved") : std::string("off"));
      file.set_attribute("/", "pose_graph_report", result.graph.message);
    });
    ctx.write_cloud("cloud", result.map, "registered_cloud", 1);
  });
}
