// semap-planes: the room's main directions, planes along them, labelled (Blodow et al. V-A).
#include <fmt/format.h>

#include "planes.hpp"
#include "preprocess.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/stage.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "planes",
      "main directions by RANSAC on the normal sphere, planes along them, labelled floor, ceiling, wall, counter_top, "
      "table, shelf, underside or front",
      {{"cloud", "registered_cloud",
        "a registered cloud with normals (semap-register's cloud; any PCD: normals are estimated when missing)"}},
      {{"planes", "planes", "HDF5: axes; per plane coefficients, label, inlier indices, hull polygon"}},
      {off_or_at_least(
           real_param("normal_radius", 0.08, "m",
                      "normals are estimated again in the cloud within this radius; 0 keeps the cloud's", 0.0, 1.0),
           0.005, "a smaller ball holds no neighbours at any laser's point spacing"),
       real_param("normal_min_spread", 0.05, "",
                  "no normal where the neighbours lie along a line (second over largest eigenvalue below this)", 0.0,
                  1.0),
       integer_param("axis_iterations", 1000, "iterations", "RANSAC iterations on the normal sphere, per axis", 1,
                     1000000),
       real_param("axis_angle_deg", 5.0, "deg", "a normal votes for a main direction within this angle", 0.1, 45.0),
       real_param("plane_angle_eps", 0.025, "rad", "a plane's normal may tilt this far from its main direction", 0.0,
                  0.5),
       real_param("point_normal_deg", 25.0, "deg",
                  "a point can belong to a plane along an axis within this normal angle", 1.0, 44.9),
       real_param("distance", 0.025, "m", "inlier distance to a plane", 0.001, 1.0),
       real_param("outline_band", 0.005, "m",
                  "a horizontal surface's outline from its inliers this close to it (not its edge faces); 0: all", 0.0,
                  1.0),
       choice_param("outline_ends", "half_density", {"half_density", "extreme"},
                    "a horizontal surface ends where its points' density halves (range noise spreads an edge's points "
                    "past it) or at its extreme points"),
       real_param("edge_face_depth", 0.03, "m",
                  "a horizontal surface ends at the edge face seen facing out across an end this far below its top (a "
                  "counter's front), else at a wall it reaches; 0: neither",
                  0.0, 0.5),
       integer_param("min_inliers", 500, "points", "a plane needs this many inliers before clustering", 3, 100000000),
       real_param("cluster_tolerance", 0.10, "m", "connected parts of a plane: points this close join", 0.001, 10.0),
       integer_param("min_cluster", 500, "points", "points per connected part of a plane", 3, 100000000),
       real_param("min_fill", 0.25, "share", "a part must cover this share of its hull with cluster_tolerance cells",
                  0.0, 1.0),
       real_param("scatter_reach", 0.10, "m",
                  "a part parallel to a surface found before it, within this of it, mostly over its outline...", 0.0,
                  1.0),
       real_param("scatter_density", 0.25, "share",
                  "...and of under this share of its measured points per m2 is its range noise (grazing beams), not a "
                  "surface; scatter_reach 0: off",
                  0.0, 1.0),
       real_param("min_floor_area", 1.0, "m2", "floor and ceiling are at least this large", 0.0, 1e6),
       real_param("wall_ceiling_gap", 0.25, "m", "a vertical plane reaching this close to the ceiling is a wall", 0.0,
                  10.0),
       real_param("counter_front_gap", 0.15, "m",
                  "a horizontal plane with a front's top edge this close below is a counter top", 0.0, 2.0),
       real_param("table_min_height", 0.5, "m", "tables stand at least this high above the floor", 0.0, 10.0),
       real_param("table_max_height", 1.0, "m", "and at most this high", 0.0, 10.0),
       choice_param("up", "z", {"z", "estimate"},
                    "z: the main direction nearest the cloud's z is up; estimate: a camera's own frame, up is the "
                    "largest plane's normal towards the sensor, and with no floor in view an upward plane of "
                    "table_min_area is a table"),
       real_param("table_min_area", 0.2, "m2",
                  "up estimated and no floor in view: an upward plane this large is a table", 0.0, 1e6)}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace pl = semap::planes;
    const auto& c = ctx.config();
    pl::Params params;
    params.axis_iterations = int(c.integer("axis_iterations"));
    params.axis_angle_deg = c.real("axis_angle_deg");
    params.plane_angle_eps = c.real("plane_angle_eps");
    params.point_normal_deg = c.real("point_normal_deg");
    params.distance = c.real("distance");
    params.outline_band = c.real("outline_band");
    params.half_density_ends = c.string("outline_ends") == "half_density";
    params.edge_face_depth = c.real("edge_face_depth");
    params.min_inliers = std::size_t(c.integer("min_inliers"));
    params.cluster_tolerance = c.real("cluster_tolerance");
    params.min_cluster = std::size_t(c.integer("min_cluster"));
    params.min_fill = c.real("min_fill");
    params.scatter_reach = c.real("scatter_reach");
    params.scatter_density = c.real("scatter_density");
    params.min_floor_area = c.real("min_floor_area");
    params.wall_ceiling_gap = c.real("wall_ceiling_gap");
    params.counter_front_gap = c.real("counter_front_gap");
    params.table_min_height = c.real("table_min_height");
    params.table_max_height = c.real("table_max_height");
    params.estimate_up = c.string("up") == "estimate";
    params.table_min_area = c.real("table_min_area");
    const auto& path = ctx.input("cloud");
    semap::PointCloud cloud = semap::read_pcd(path);
    // The normals of the scans were estimated per scan, where a sparse tilting scan often has
    // only its own scan line nearby; in the map the lines of all scans are close together.
    const double normal_radius = c.real("normal_radius");
    const bool estimated = !cloud.has_normals();
    if (estimated && !cloud.empty())
      semap::log().warn("{}: no normals; estimating them (their signs are arbitrary, so are floor and ceiling)", path.filename().string());
    if ((normal_radius > 0 || estimated) && !cloud.empty()) {
      const std::vector<Eigen::Vector3f> given = cloud.normals;
      semap::preprocess::estimate_normals(cloud, semap::preprocess::NormalSearch::Radius, 0, normal_radius > 0 ? normal_radius : 0.08,
                                          c.real("normal_min_spread"));
      for (std::size_t i = 0; i < given.size(); ++i)  // keep the side the scans saw
        if (given[i].allFinite() && cloud.normals[i].allFinite() && given[i].dot(cloud.normals[i]) < 0) cloud.normals[i] = -cloud.normals[i];
    }
    pl::Report report;
    pl::PlaneSet set = pl::find_planes(cloud, params, ctx.seed(), report);
    set.normals_estimated = estimated;
    auto& log = semap::log();
    if (cloud.empty()) log.warn("{}: the cloud is empty; no planes", path.filename().string());
    log.info(
        "{} points ({} with a normal): {} planes of at least {} inliers, {} parts kept, {} parts under {} points and "
        "{} filling "
        "under {} of their outline dropped, {} parts dropped as a surface's range noise",
        report.points, report.with_normal, report.candidate_planes, params.min_inliers, set.planes.size(),
        report.small_parts, params.min_cluster, report.sparse_parts, params.min_fill, report.scatter_parts);
    for (std::size_t i = 0; i < set.planes.size(); ++i) {
      const auto& p = set.planes[i];
      const int faces = i < report.face_ends.size() ? report.face_ends[i] : 0;
      log.info("plane {}: {} ({} points, {:.2f} m2, centre {:.2f} {:.2f} {:.2f}){}", i, pl::to_string(p.label), p.inliers.size(), p.area,
               p.centroid.x(), p.centroid.y(), p.centroid.z(), faces > 0 ? fmt::format(", {} of its ends at a face", faces) : "");
    }
    if (!cloud.empty() && !report.found_floor)
      log.warn("{}: no floor (no upward plane of at least {} m2); tables are not told from shelves", path.filename().string(),
               params.min_floor_area);
    if (!cloud.empty() && !report.found_ceiling) log.warn("{}: no ceiling; walls are the vertical planes at least 2 m tall", path.filename().string());
    ctx.write_hdf5("planes", "planes", 1, [&](semap::H5File& file) { pl::write_plane_set(file, set); });
  });
}
