// semap-register: poses of a dataset's scans in one map frame (issue 4, first method: planar ICP
// scan-to-map; the other variants and the pose graph come next).
#include "register.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/progress.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/stage.hpp"

namespace {

namespace fs = std::filesystem;

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "register",
      "register the scans of a dataset into one map frame from their odometry (planar ICP, scan to map)",
      {{"dataset", "dataset", "the dataset folder: scans/scan_NNN.h5 give each scan's odometry"},
       {"clouds", "preprocessed_scans", "folder of preprocessed scan_NNN.pcd (normals, curvature), one per raw scan"}},
      {{"poses", "poses", "HDF5: map-from-scan per scan and the per-scan ICP result"},
       {"cloud", "registered_cloud", "PCD: every registered scan in the map frame, one point per map voxel"}},
      {choice_param("method", "planar_icp", {"planar_icp"}, "registration method (icp, point_to_plane and gicp to come)"),
       real_param("start_distance", 0.5, "m", "correspondence distance of the first iterations", 0.01, 10.0),
       real_param("overlap_radius", 0.10, "m", "final correspondence distance (the paper's r)", 0.005, 5.0),
       real_param("height_band", 0.01, "m", "largest |dz| of a correspondence", 0.0001, 1.0),
       real_param("curvature_band", 0.01, "", "largest |dcurvature| of a correspondence", 0.0, 1.0),
       integer_param("max_iterations", 100, "iterations", "per scan", 1, 10000),
       real_param("map_voxel", 0.03, "m", "the map keeps one point per voxel of this size", 0.001, 1.0),
       bool_param("local_step", true, "align the sweeps of each pose to each other before the pose is registered")}};
  return s;
}

Eigen::Isometry3d planar_pose(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, 0);
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace reg = semap::register_scans;
    const auto& c = ctx.config();
    reg::RegisterParams params;
    params.icp.start_distance = c.real("start_distance");
    params.icp.overlap_radius = c.real("overlap_radius");
    params.icp.height_band = c.real("height_band");
    params.icp.curvature_band = c.real("curvature_band");
    params.icp.max_iterations = int(c.integer("max_iterations"));
    params.map_voxel = c.real("map_voxel");
    params.local_step = c.boolean("local_step");

    const auto raw = ctx.folder_files("dataset", "scans", ".h5");
    std::vector<semap::PointCloud> scans;
    std::vector<Eigen::Isometry3d> odometry;
    for (const auto& path : raw) {
      const fs::path cloud = ctx.input("clouds") / (path.stem().string() + ".pcd");
      if (!fs::is_regular_file(cloud)) throw semap::InputError(cloud.string(), "no preprocessed cloud for raw scan " + path.filename().string());
      scans.push_back(semap::read_pcd(cloud));
      if (!scans.back().has_normals()) throw semap::InputError(cloud.string(), "has no normals (run semap-preprocess first)");
      const semap::RawScan scan = semap::read_raw_scan(path);
      if (!std::isfinite(scan.odometry_x) || !std::isfinite(scan.odometry_y) || !std::isfinite(scan.odometry_yaw))
        throw semap::InputError(path.string(), "odometry is not finite");
      odometry.push_back(planar_pose(scan.odometry_x, scan.odometry_y, scan.odometry_yaw));
    }
    semap::PointCloud map;
    const auto results = reg::register_to_map(scans, odometry, params, map);
    std::size_t failed = 0;
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto& r = results[i];
      const Eigen::Isometry3d moved = odometry[i].inverse() * r.map_from_scan;
      semap::log().info("{}: {}/{} sweeps aligned locally (largest turn correction {:.2f} deg); {} after {} iterations, "
                        "{} correspondences, rmse {:.4f} m; moved {:.3f} m, {:.2f} deg from odometry",
                        raw[i].stem().string(), r.local.aligned + (r.local.sweeps > 0), r.local.sweeps, r.local.largest_correction_deg,
                        r.pair.converged ? "converged" : "NOT converged", r.pair.iterations, r.pair.correspondences, r.pair.rmse,
                        moved.translation().norm(), std::abs(Eigen::AngleAxisd(moved.linear()).angle()) * 180 / M_PI);
      failed += !r.pair.converged;
    }
    if (failed) semap::log().warn("{} of {} scans did not converge; they keep their last estimate and are left out of the map", failed, results.size());
    ctx.write_hdf5("poses", "poses", 1, [&](semap::H5File& file) {
      const std::uint64_t n = results.size();
      std::vector<double> poses, odom, rmse;
      std::vector<std::int32_t> converged, iterations;
      std::vector<std::int64_t> correspondences;
      for (std::size_t i = 0; i < n; ++i) {
        const auto m = semap::matrix_row_major(results[i].map_from_scan);
        poses.insert(poses.end(), m.begin(), m.end());
        const auto o = semap::matrix_row_major(odometry[i]);
        odom.insert(odom.end(), o.begin(), o.end());
        converged.push_back(results[i].pair.converged);
        iterations.push_back(results[i].pair.iterations);
        correspondences.push_back(std::int64_t(results[i].pair.correspondences));
        rmse.push_back(results[i].pair.rmse);
      }
      file.write<double>("/map_from_scan", poses, {n, 4, 4});
      file.write<double>("/odometry", odom, {n, 4, 4});
      file.write<std::int32_t>("/pair/converged", converged, {n});
      file.write<std::int32_t>("/pair/iterations", iterations, {n});
      file.write<std::int64_t>("/pair/correspondences", correspondences, {n});
      file.write<double>("/pair/rmse", rmse, {n});
      std::string names;
      for (const auto& p : raw) names += (names.empty() ? "" : ",") + p.stem().string();
      file.set_attribute("/map_from_scan", "scans", names);
      file.set_attribute("/", "method", ctx.config().string("method"));
    });
    ctx.write_cloud("cloud", map, "registered_cloud", 1);
  });
}
