// semap-interact: articulation models from the gripper trajectories of opening fronts
// (Blodow et al. V-C; model selection by BIC as Sturm et al. 2011). Today the trajectory fit;
// the temporal difference of the scans before and after joins it.
#include <algorithm>
#include <cmath>
#include <limits>

#include "articulation.hpp"
#include "semap/common/atomic_file.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/pointcloud.hpp"
#include "semap/common/raw_scan.hpp"
#include "picture.hpp"
#include "resolve_fronts.hpp"
#include "temporal_difference.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/stage.hpp"
#include "trajectory.hpp"

namespace {

namespace fs = std::filesystem;

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "interact",
      "articulation models (rigid, prismatic, revolute; chosen by BIC) from the gripper trajectories of opening fronts",
      {{"dataset", "dataset", "a simulated dataset: every interactions/NNN/trajectory.h5", false},
       {"trajectory", "gripper_trajectory", "a trajectory: gripper_trajectory HDF5 or a text log of x y z per line",
        false, true},
       {"cloud", "registered_cloud", "with the dataset: the registered map the fronts were found in (resolves them)",
        false},
       {"planes", "planes", "its planes", false},
       {"fixtures", "fixtures", "its fixtures", false},
       {"hypotheses", "hypotheses", "its front hypotheses (semap-fronts), resolved by the openings", false},
       {"poses", "poses",
        "with the hypotheses: the registration the map came from; each episode's pose estimate is put into the map "
        "through the registered scan nearest it (the map's frame is its first scan's estimate, not the odometry's)",
        false}},
      {{"articulation", "articulation",
        "HDF5: per interaction the joint type, axis, origin, radius, range, residual, BIC of each model; the front's "
        "width, height and depth from the scans before and after (dataset episodes)"},
       {"diffs", "interaction_diffs",
        "folder: per episode the points only the scan after opening has (PCD; label 1: the front that moved, 2: its "
        "face, measured)",
        false, false, OutputKind::Folder},
       {"fronts", "hypotheses",
        "with cloud, planes, fixtures, hypotheses: the hypotheses with every opened front measured, not ambiguous",
        false},
       {"pictures", "interaction_pictures",
        "folder: per interaction a PNG of the trajectory with both fitted models and of the front that moved", false,
        false, OutputKind::Folder}},
      {real_param("sigma", 0.01, "m", "position noise of the gripper (Sturm et al.: about 1 cm)", 1e-5, 1.0),
       real_param("outlier_sigmas", 3.0, "sigma", "residuals beyond this many sigma are outliers (a slipping grasp)",
                  0.5, 100.0),
       integer_param("iterations", 500, "samples", "RANSAC samples per model", 1, 1000000),
       real_param("min_motion", 0.02, "m", "a trajectory that moves less did not articulate", 0.0, 10.0),
       real_param("min_decisive_motion", 0.10, "m",
                  "a shorter trajectory cannot tell a door from a drawer: not articulated", 0.0, 10.0),
       real_param("diff_radius", 0.03, "m",
                  "a point of the scan after with a point of the scan before this close did not move...", 0.001, 1.0),
       real_param("beam_tolerance", 0.2, "deg",
                  "...unless the scan before saw past it on beams this close to its own (one standpoint; 0: off)", 0.0,
                  5.0),
       real_param(
           "veiling_min_angle_deg", 10, "deg",
           "what is new is decided without mixed points and grazing returns: a point lying behind a neighbouring "
           "return of its line on a segment within this angle of its beam (semap-preprocess's test; 0: off)",
           0.0, 45.0),
       real_param("min_common", 0.5, "share",
                  "scans before and after sharing fewer of their points are not of one standpoint", 0.0, 1.0),
       real_param("outlier_radius", 0.05, "m", "radius outlier removal of the difference: neighbourhood...", 0.001,
                  1.0),
       integer_param("outlier_neighbours", 3, "points", "...and the neighbours a point needs in it", 0, 1000),
       real_param("diff_cluster_tolerance", 0.10, "m", "clusters of the difference", 0.001, 1.0),
       integer_param("diff_min_cluster", 30, "points", "points per cluster of the difference", 1, 1000000),
       real_param("front_reach", 0.5, "m",
                  "the front's cluster (the nearest) comes this close to the gripper's final position", 0.001, 5.0),
       real_param("door_thickness", 0.04, "m", "a door's points lie this close to its opened plane", 0.001, 1.0),
       real_param("max_radius", 1.0, "m",
                  "a circle larger than this is a line (kitchen fronts are at most 0.9 m wide: a fridge door)", 0.01,
                  1000.0)}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace in = semap::interact;
    const auto& c = ctx.config();
    in::Params params;
    params.sigma = c.real("sigma");
    params.outlier_sigmas = c.real("outlier_sigmas");
    params.iterations = int(c.integer("iterations"));
    params.min_motion = c.real("min_motion");
    params.max_radius = c.real("max_radius");
    params.min_decisive_motion = c.real("min_decisive_motion");
    in::DiffParams diff;
    diff.diff_radius = c.real("diff_radius");
    diff.beam_tolerance_deg = c.real("beam_tolerance");
    diff.outlier_radius = c.real("outlier_radius");
    diff.min_common = c.real("min_common");
    diff.outlier_neighbours = std::size_t(c.integer("outlier_neighbours"));
    diff.cluster_tolerance = c.real("diff_cluster_tolerance");
    diff.min_cluster = std::size_t(c.integer("diff_min_cluster"));
    diff.front_reach = c.real("front_reach");
    diff.door_thickness = c.real("door_thickness");
    std::vector<std::pair<std::string, fs::path>> runs;  // name, trajectory file (an episode's scans beside it)
    if (ctx.has_input("dataset")) {
      // A dataset without episodes (no handle, nowhere to stand) is evidence of nothing opened:
      // the outputs are written empty and say so, and the map types its fronts from their shape.
      if (!fs::is_directory(ctx.input("dataset")))
        throw semap::InputError(ctx.input("dataset").string(), "is not a dataset folder");
      const fs::path folder = ctx.input("dataset") / "interactions";
      std::vector<fs::path> episodes;
      if (fs::is_directory(folder))
        for (const auto& e : fs::directory_iterator(folder))
          if (fs::is_regular_file(e.path() / "trajectory.h5")) episodes.push_back(e.path());
      if (episodes.empty())
        semap::log().warn(
            "{}: no interaction episodes (its truth.json lists the fronts not opened and why): nothing to fit",
            ctx.input("dataset").string());
      std::sort(episodes.begin(), episodes.end());
      for (const auto& e : episodes) runs.emplace_back("interaction_" + e.filename().string(), e / "trajectory.h5");
    }
    if (ctx.has_input("trajectory"))
      for (const auto& t : ctx.inputs("trajectory")) runs.emplace_back((t.parent_path().filename() / t.stem()).string(), t);
    if (runs.empty() && !ctx.has_input("dataset"))
      throw semap::InputError(ctx.has_input("dataset") ? ctx.input("dataset").string() : "semap-interact",
                              "no trajectories to fit (give --in dataset= or --in trajectory=)");
    std::vector<in::Articulation> fits;
    std::vector<in::FrontMeasure> fronts;
    std::vector<std::size_t> samples;
    std::vector<std::vector<Eigen::Vector3d>> trajectories;
    const bool resolve = ctx.has_input("hypotheses");
    if (resolve != ctx.has_output("fronts") || (resolve && (!ctx.has_input("cloud") || !ctx.has_input("planes") || !ctx.has_input("fixtures") ||
                                                           !ctx.has_input("dataset"))))
      throw semap::InputError(resolve ? ctx.input("hypotheses").string() : "semap-interact",
                              "resolving fronts needs --in dataset, cloud, planes, fixtures, hypotheses and --out fronts together");
    std::vector<in::Opening> openings;
    // The map's frame is its first scan's pose estimate: far from that scan, the estimate's
    // yaw error alone moves an episode's odometry guess by decimetres in the map (2 degrees at
    // 12 m: 42 cm on the IAI apartment). The registered scan nearest the episode maps its
    // estimate into the map as that scan's own registration did.
    const semap::ScanPoses registration = ctx.has_input("poses") ? semap::read_scan_poses(ctx.input("poses")) : semap::ScanPoses{};
    if (ctx.has_input("poses") && registration.odometry.empty())
      throw semap::InputError(ctx.input("poses").string(), "has no /odometry: not a registration's poses");
    auto map_from_odometry_near = [&](const Eigen::Isometry3d& estimate) {
      int nearest = -1;
      for (std::size_t i = 0; i < registration.odometry.size(); ++i)
        if (registration.registered[i] && (nearest < 0 || (registration.odometry[i].translation() - estimate.translation()).norm() <
                                                              (registration.odometry[std::size_t(nearest)].translation() - estimate.translation()).norm()))
          nearest = int(i);
      if (nearest < 0) return estimate;
      return Eigen::Isometry3d(registration.map_from_scan[std::size_t(nearest)] * registration.odometry[std::size_t(nearest)].inverse() * estimate);
    };
    // All sweeps of a raw scan in its scan frame, without the points of the veiling test at
    // min_angle_deg (0: all). A real laser's mixed points at depth edges and its grazing returns
    // differ from scan to scan: left in, the difference of two scans is full of them and the
    // front's cluster chains to the floor.
    const double veiling_min_angle_deg = c.real("veiling_min_angle_deg");
    auto scan_points = [](const semap::RawScan& scan, double min_angle_deg) {
      std::vector<Eigen::Vector3f> points;
      for (const auto& sweep : scan.sweeps)
        for (const auto& p : in::unveiled_points(sweep.points, sweep.sensor_origin, min_angle_deg))
          points.push_back((sweep.base_from_sweep * p.cast<double>()).cast<float>());
      return points;
    };
    auto& log = semap::log();
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const auto positions = in::read_trajectory(runs[r].second);
      samples.push_back(positions.size());
      if (ctx.has_output("pictures")) trajectories.push_back(positions);
      fits.push_back(in::fit_articulation(positions, params, ctx.seed() + r));
      const auto& f = fits.back();
      const fs::path episode = runs[r].second.parent_path();
      fronts.emplace_back();
      if (runs[r].second.filename() == "trajectory.h5" && fs::is_regular_file(episode / "before.h5") && fs::is_regular_file(episode / "after.h5")) {
        const semap::RawScan raw_before = semap::read_raw_scan(episode / "before.h5", false), raw_after = semap::read_raw_scan(episode / "after.h5", false);
        const auto before = scan_points(raw_before, veiling_min_angle_deg);
        auto sensor_of = [](const semap::RawScan& scan) -> std::optional<Eigen::Vector3d> {
          if (scan.sweeps.size() != 1) return std::nullopt;
          return scan.sweeps[0].base_from_sweep * scan.sweeps[0].sensor_origin.cast<double>();
        };
        const auto after = scan_points(raw_after, veiling_min_angle_deg);
        // With the veiling test, the whole scans too: the cluster takes their grazing returns back.
        const bool veiled = veiling_min_angle_deg > 0;
        const auto whole_before = veiled ? scan_points(raw_before, 0) : std::vector<Eigen::Vector3f>{};
        const auto whole_after = veiled ? scan_points(raw_after, 0) : std::vector<Eigen::Vector3f>{};
        fronts.back() =
            in::measure_front(before, after, f, positions, diff, sensor_of(raw_after), sensor_of(raw_before),
                              veiled ? &whole_before : nullptr, veiled ? &whole_after : nullptr);
        if (resolve)
          openings.push_back({runs[r].first, f, fronts.back(), positions, before,
                              map_from_odometry_near(semap::planar_isometry(raw_before.odometry_x, raw_before.odometry_y,
                                                                            raw_before.odometry_yaw))});
        const auto& m = fronts.back();
        if (m.valid)
          log.info("{}: front {:.3f} x {:.3f} m, depth {:.3f} m ({} of {} points that appeared)", runs[r].first, m.width, m.height, m.depth,
                   m.front.size(), m.difference.size());
        else
          log.warn("{}: front not measured: {}", runs[r].first, m.why);
      } else {
        fronts.back().why = "no scans before and after";
      }
      if (f.type == in::JointType::NotArticulated) {
        log.warn("{}: not articulated: {}", runs[r].first, f.why);
        continue;
      }
      const auto& m = f.chosen();
      log.info("{}: {} ({} positions, {} inliers), axis {:.3f} {:.3f} {:.3f}, {}{:.3f} {}, rms {:.2f} cm; BIC rigid {:.0f}, prismatic {}, revolute {}",
               runs[r].first, in::to_string(f.type), positions.size(), m.inliers, m.axis.x(), m.axis.y(), m.axis.z(),
               f.type == in::JointType::Revolute ? "radius " + std::to_string(m.radius).substr(0, 5) + " m, range " : "range ",
               f.type == in::JointType::Revolute ? m.range * 180 / M_PI : m.range, f.type == in::JointType::Revolute ? "deg" : "m", m.rms * 100,
               f.rigid.bic, f.prismatic.valid ? std::to_string(long(f.prismatic.bic)) : "-", f.revolute.valid ? std::to_string(long(f.revolute.bic)) : "-");
    }
    // Per run: the map from its standpoint and the map's handle it pulled, when it was resolved.
    std::vector<std::optional<Eigen::Isometry3d>> map_from_standpoint(runs.size());
    std::vector<int> handle_pulled(runs.size(), -1);
    if (resolve) {
      const semap::PointCloud map = semap::read_pcd(ctx.input("cloud"));
      const auto planes = semap::planes::read_plane_set(ctx.input("planes"));
      const auto fixtures = semap::fixtures::read_fixture_set(ctx.input("fixtures"));
      const auto hypotheses = semap::fronts::read_hypotheses(ctx.input("hypotheses"));
      if (planes.cloud_points != map.size() || fixtures.cloud_points != map.size())
        throw semap::InputError(ctx.input("cloud").string(), "the planes and fixtures were found in another cloud");
      in::ResolveReport report;
      const auto resolved = in::resolve_fronts(map, planes, fixtures, hypotheses, openings, report);
      for (const auto& note : report.notes) log.warn("{}", note);
      for (std::size_t k = 0; k < openings.size(); ++k)
        for (std::size_t r = 0; r < runs.size(); ++r)
          if (runs[r].first == openings[k].name) map_from_standpoint[r] = report.map_from_standpoint[k], handle_pulled[r] = report.handle[k];
      std::size_t ambiguous = 0;
      for (const auto& h : resolved) ambiguous += h.ambiguous;
      log.info("{} of {} openings resolved their front; {} hypotheses, {} still ambiguous", report.resolved, openings.size(), resolved.size(), ambiguous);
      ctx.write_hdf5("fronts", "hypotheses", 1, [&](semap::H5File& file) { semap::fronts::write_hypotheses(file, resolved, map.size(), map.has_rgb()); });
    }
    ctx.write_hdf5("articulation", "articulation", 1, [&](semap::H5File& file) {
      const std::uint64_t n = fits.size();
      const double nan = std::numeric_limits<double>::quiet_NaN();
      std::vector<std::int32_t> type, inliers, count;
      std::vector<double> axis, origin, radius, range, rms, bic;
      std::vector<double> p_axis, p_origin, p_range, p_rms, r_axis, r_origin, r_radius, r_range, r_rms;
      std::string names, why;
      auto push3 = [](std::vector<double>& v, const Eigen::Vector3d& x) { v.insert(v.end(), {x.x(), x.y(), x.z()}); };
      for (std::size_t i = 0; i < n; ++i) {
        const auto& f = fits[i];
        const bool fitted = f.type != in::JointType::NotArticulated;
        const auto& m = f.chosen();
        type.push_back(std::int32_t(f.type));
        count.push_back(std::int32_t(samples[i]));
        inliers.push_back(fitted ? std::int32_t(m.inliers) : 0);
        push3(axis, fitted ? m.axis : Eigen::Vector3d::Constant(nan));
        push3(origin, fitted ? m.origin : Eigen::Vector3d::Constant(nan));
        radius.push_back(fitted && f.type == in::JointType::Revolute ? m.radius : nan);
        range.push_back(fitted ? m.range : nan);
        rms.push_back(fitted ? m.rms : nan);
        bic.insert(bic.end(), {fitted ? f.rigid.bic : nan, f.prismatic.valid ? f.prismatic.bic : nan, f.revolute.valid ? f.revolute.bic : nan});
        push3(p_axis, f.prismatic.valid ? f.prismatic.axis : Eigen::Vector3d::Constant(nan));
        push3(p_origin, f.prismatic.valid ? f.prismatic.origin : Eigen::Vector3d::Constant(nan));
        p_range.push_back(f.prismatic.valid ? f.prismatic.range : nan);
        p_rms.push_back(f.prismatic.valid ? f.prismatic.rms : nan);
        push3(r_axis, f.revolute.valid ? f.revolute.axis : Eigen::Vector3d::Constant(nan));
        push3(r_origin, f.revolute.valid ? f.revolute.origin : Eigen::Vector3d::Constant(nan));
        r_radius.push_back(f.revolute.valid ? f.revolute.radius : nan);
        r_range.push_back(f.revolute.valid ? f.revolute.range : nan);
        r_rms.push_back(f.revolute.valid ? f.revolute.rms : nan);
        names += (i ? "," : "") + runs[i].first;
        why += (i ? ";" : "") + f.why;
      }
      file.write("/type", type, {n});
      file.write("/samples", count, {n});
      file.write("/inliers", inliers, {n});
      file.write("/axis", axis, {n, 3});
      file.write("/origin", origin, {n, 3});
      file.write("/radius", radius, {n});
      file.write("/range", range, {n});
      file.write("/rms", rms, {n});
      file.write("/bic", bic, {n, 3});
      file.write("/prismatic/axis", p_axis, {n, 3});
      file.write("/prismatic/origin", p_origin, {n, 3});
      file.write("/prismatic/range", p_range, {n});
      file.write("/prismatic/rms", p_rms, {n});
      file.write("/revolute/axis", r_axis, {n, 3});
      file.write("/revolute/origin", r_origin, {n, 3});
      file.write("/revolute/radius", r_radius, {n});
      file.write("/revolute/range", r_range, {n});
      file.write("/revolute/rms", r_rms, {n});
      file.set_attribute("/", "names", names);
      if (n == 0)
        file.set_attribute("/", "empty_because",
                           std::string("the dataset has no interaction episodes: no front was opened"));
      file.set_attribute("/type", "names", std::string("not_articulated,rigid,prismatic,revolute"));
      file.set_attribute("/type", "why", why);
      std::vector<double> width, height, depth;
      std::string front_why;
      for (std::size_t i = 0; i < n; ++i) {
        const auto& m = fronts[i];
        width.push_back(m.valid ? m.width : nan);
        height.push_back(m.valid ? m.height : nan);
        depth.push_back(m.valid ? m.depth : nan);
        front_why += (i ? ";" : "") + m.why;
      }
      file.write("/front/width", width, {n});
      file.write("/front/height", height, {n});
      file.write("/front/depth", depth, {n});
      file.set_attribute("/front/width", "why", front_why);
      if (resolve) {
        // The joint into the map: map_from_standpoint (row-major 4x4, NaN where the scan before
        // did not register) and the map's handle pulled (-1: none within reach of the grasp).
        std::vector<double> transforms;
        std::vector<std::int32_t> handles;
        for (std::size_t i = 0; i < n; ++i) {
          const auto rows = map_from_standpoint[i] ? semap::matrix_row_major(*map_from_standpoint[i]) : std::vector<double>(16, nan);
          transforms.insert(transforms.end(), rows.begin(), rows.end());
          handles.push_back(handle_pulled[i]);
        }
        file.write("/in_map/map_from_standpoint", transforms, {n, 4, 4});
        file.write("/in_map/handle", handles, {n});
      }
    });
    auto file_stem = [&](std::size_t i) { return runs[i].first.substr(runs[i].first.find_last_of('/') + 1); };
    if (ctx.has_output("pictures"))
      ctx.write_directory("pictures", "interaction_pictures", 1, [&](const fs::path& folder) {
        for (std::size_t i = 0; i < fits.size(); ++i) {
          const auto png = semap::encode_png(in::interaction_picture(trajectories[i], fits[i], fronts[i]));
          semap::write_file_atomically(folder / (file_stem(i) + ".png"), std::string(png.begin(), png.end()));
        }
      });
    if (ctx.has_output("diffs"))
      ctx.write_directory("diffs", "interaction_diffs", 1, [&](const fs::path& folder) {
        for (std::size_t i = 0; i < fronts.size(); ++i) {
          semap::PointCloud cloud;
          cloud.points = fronts[i].difference;
          cloud.labels.assign(cloud.points.size(), 0);
          for (auto k : fronts[i].front) cloud.labels[k] = 1;
          for (auto k : fronts[i].face_index) cloud.labels[k] = 2;
          cloud.width = std::uint32_t(cloud.size());
          semap::write_file_atomically(folder / (file_stem(i) + ".pcd"),
                                       semap::encode_pcd(cloud, semap::PcdFormat::BinaryCompressed));
        }
      });
  });
}
