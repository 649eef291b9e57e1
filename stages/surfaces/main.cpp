// semap-surfaces: horizontal surfaces (tables, counters, shelves) per scan by iterative RANSAC,
// moved into the map frame with the scans' poses and merged across scans (Trevor, Rogers,
// Christensen IV); or the surfaces of one cloud in its own frame, the up direction given or
// estimated (real table-top clouds in a camera frame).
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>

#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/image.hpp"
#include "semap/common/log.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/plot.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/stage.hpp"
#include "semap/common/threads.hpp"
#include "surface_file.hpp"
#include "surfaces.hpp"

namespace fs = std::filesystem;

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "surfaces",
      "horizontal surfaces per scan by iterative RANSAC and euclidean clustering, in the map frame, merged across "
      "scans (Trevor et al.)",
      {{"clouds", "preprocessed_scans", "folder of scans (scan_NNN.pcd in each scan's frame), with poses", false},
       {"poses", "poses", "the scans' map-from-scan (semap-register's poses)", false},
       {"cloud", "cloud", "or one cloud, surfaces in its own frame", false}},
      {{"surfaces", "surfaces",
        "HDF5: per surface height, normal, hull, areas, the scans it was seen in (and its points' indices in a single "
        "cloud)"},
       {"surface_clouds", "surface_clouds", "folder: surface_NNN.pcd, each surface's points in the map frame", false,
        false, OutputKind::Folder},
       {"picture", "surfaces_picture", "PNG: top-down, one colour per surface over the scans' points", false}},
      {real_param("distance", 0.02, "m", "RANSAC inlier distance", 0.001, 1.0),
       bool_param("noise_band", true,
                  "the final inliers within five robust sigmas of the plane's own noise, at most distance"),
       integer_param("iterations", 1000, "iterations", "RANSAC iterations at most per plane (fewer once 99.9 % sure)",
                     1, 10000000),
       real_param("sample_radius", 0.15, "m",
                  "a RANSAC hypothesis's second and third points are drawn within this of its first (0: anywhere)", 0.0,
                  10.0),
       real_param("horizontal_deg", 10.0, "deg", "a plane this close to level is a surface", 0.1, 45.0),
       real_param("normal_deg", 30.0, "deg",
                  "where the cloud has normals, an inlier's normal lies this close to the plane's", 1.0, 90.0),
       real_param("grazing_deg", 5.0, "deg",
                  "points seen this flat onto the plane are inliers by distance alone (their normals are noise)", 0.0,
                  45.0),
       real_param("cluster_tolerance", 0.10, "m", "a surface's points join within this (Trevor et al.: 10 cm)", 0.001,
                  10.0),
       integer_param("min_points", 500, "points", "a plane and a surface need this many (Trevor et al.: 500)", 3,
                     100000000),
       real_param("min_height", 0.3, "m", "surfaces lower than this are not reachable (the floor is not one)", -10.0,
                  10.0),
       real_param("max_height", 2.2, "m", "nor higher than this (the ceiling)", -10.0, 10.0),
       real_param(
           "min_fill", 0.25, "share",
           "a surface covers this share of its hull with cluster_tolerance cells (a scan line along a wall does not)",
           0.0, 1.0),
       real_param("min_width", 0.10, "m", "a surface is this wide across (a band of points along a wall is not)", 0.0,
                  10.0),
       bool_param(
           "drop_wall_points", true,
           "a plane's points with the cloud going on straight above and below them are a wall's band, not a surface's"),
       real_param(
           "min_elevation_deg", 3.0, "deg",
           "a surface is seen from above, the sensor this far over it (not the laser's own height, not undersides)",
           0.0, 89.0),
       real_param("shadow_gap", 0.5, "m",
                  "a camera cloud's pieces of one plane this close are one surface where the gap between them "
                  "is shadow or what stands in front of the plane (an object on a table); 0 = off",
                  0.0, 5.0),
       real_param("merge_distance", 0.05, "m",
                  "surfaces of different scans with points this close, at heights this close, are one", 0.0, 1.0),
       bool_param("join_fragments", true,
                  "clusters below min_points (from fragment_min_points) join a surface of their height they touch, "
                  "never stand alone"),
       integer_param("fragment_min_points", 50, "points", "a fragment has this many points", 3, 100000000),
       real_param("fragment_height", 0.02, "m", "a fragment joins a surface this close to its height", 0.0, 1.0),
       off_or_at_least(real_param("thin_voxel", 0.01, "m",
                                  "a merged surface keeps one point per voxel this size (0: all)", 0.0, 1.0),
                       0.001, "a laser's range noise is millimetres: a finer grid keeps every point, only slower"),
       choice_param("up", "z", {"z", "estimate"},
                    "z: the map's z axis, heights above its floor; estimate: the normal of the cloud's largest plane "
                    "towards the sensor "
                    "(camera-frame clouds; no height band)")}};
  return s;
}

std::uint64_t scan_seed(std::uint64_t seed, std::size_t scan) { return seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull * (scan + 1); }

// Top-down: the scans' points grey, each surface in its colour, 1 cm per pixel at most.
semap::Image picture(const std::vector<semap::surfaces::Surface>& surfaces, const std::vector<Eigen::Vector2d>& background,
                     const semap::surfaces::Frame& frame) {
  Eigen::AlignedBox2d box;
  for (const auto& q : background) box.extend(q);
  for (const auto& s : surfaces)
    for (const auto& p : s.points) box.extend(frame.level(p));
  const double span = std::max(box.sizes().maxCoeff(), 0.1), scale = std::min(100.0, 900.0 / span);
  const int w = int(box.sizes().x() * scale) + 20, h = int(box.sizes().y() * scale) + 20;
  semap::Image image = semap::blank_image(w, h);
  auto px = [&](const Eigen::Vector2d& q) { return Eigen::Vector2d(10 + (q.x() - box.min().x()) * scale, h - 10 - (q.y() - box.min().y()) * scale); };
  for (const auto& q : background) {
    const auto p = px(q);
    semap::draw_dot(image, p.x(), p.y(), 1, 0xC8C8C8);
  }
  for (std::size_t k = 0; k < surfaces.size(); ++k)
    for (const auto& point : surfaces[k].points) {
      const auto p = px(frame.level(point));
      semap::draw_dot(image, p.x(), p.y(), 2, semap::palette_colour(k));
    }
  return image;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace sf = semap::surfaces;
    const auto& c = ctx.config();
    sf::Params p;
    p.distance = c.real("distance");
    p.iterations = int(c.integer("iterations"));
    p.sample_radius = c.real("sample_radius");
    p.noise_band = c.boolean("noise_band");
    p.horizontal_deg = c.real("horizontal_deg");
    p.normal_deg = c.real("normal_deg");
    p.grazing_deg = c.real("grazing_deg");
    p.cluster_tolerance = c.real("cluster_tolerance");
    p.min_points = std::size_t(c.integer("min_points"));
    p.min_height = c.real("min_height");
    p.max_height = c.real("max_height");
    p.min_fill = c.real("min_fill");
    p.min_width = c.real("min_width");
    p.drop_wall_points = c.boolean("drop_wall_points");
    p.min_elevation_deg = c.real("min_elevation_deg");
    p.merge_distance = c.real("merge_distance");
    p.shadow_gap = c.real("shadow_gap");
    p.thin_voxel = c.real("thin_voxel");
    p.join_fragments = c.boolean("join_fragments");
    p.fragment_min_points = std::size_t(c.integer("fragment_min_points"));
    p.fragment_height = c.real("fragment_height");
    if (p.min_height >= p.max_height) throw semap::InputError("surfaces.min_height", "must be below surfaces.max_height");
    const bool single = ctx.has_input("cloud");
    if (single == ctx.has_input("clouds")) throw semap::InputError("--in", "give exactly one of cloud=FILE and clouds=DIR (with poses=FILE)");
    if (!single && !ctx.has_input("poses")) throw semap::InputError("--in", "clouds=DIR needs poses=FILE (the scans' map-from-scan)");
    auto& log = semap::log();

    // The scans in the map frame.
    std::vector<semap::PointCloud> scans;
    std::vector<std::string> names;
    if (single) {
      scans.push_back(semap::read_pcd(ctx.input("cloud")));
      // A camera's organized cloud without normals: from its pixel neighbours (NaN where unsure).
      if (!scans.back().has_normals() && scans.back().height > 1) scans.back().normals = sf::organized_normals(scans.back());
      names.push_back(ctx.input("cloud").stem().string());
    } else {
      const auto poses = semap::read_scan_poses(ctx.input("poses"));
      std::vector<std::size_t> pose_of;
      std::vector<fs::path> files;
      for (std::size_t i = 0; i < poses.names.size(); ++i) {
        if (!poses.registered[i]) {
          log.warn("{}: not registered, left out", poses.names[i]);
          continue;
        }
        const fs::path file = ctx.input("clouds") / (poses.names[i] + ".pcd");
        if (!fs::is_regular_file(file)) throw semap::InputError(file.string(), "no cloud for scan " + poses.names[i] + " of the poses");
        pose_of.push_back(i);
        files.push_back(file);
        names.push_back(poses.names[i]);
      }
      // Read side by side: each cloud's decoding is single-threaded.
      scans.resize(pose_of.size());
      semap::parallel_for_each_index(pose_of.size(), [&](std::size_t k) {
        const std::size_t i = pose_of[k];
        semap::PointCloud cloud = semap::read_pcd(files[k]);
        const Eigen::Isometry3f m = poses.map_from_scan[i].cast<float>();
        for (auto& q : cloud.points) q = m * q;
        for (auto& n : cloud.normals) n = m.linear() * n;
        cloud.sensor_origin = m * cloud.sensor_origin;
        scans[k] = std::move(cloud);
      });
      if (scans.empty()) throw semap::InputError(ctx.input("poses").string(), "no registered scan");
    }
    Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    if (c.string("up") == "estimate") {
      up = sf::estimate_up(scans.front(), p, scan_seed(ctx.seed(), 0));
      p.height_band = false;
      log.info("up estimated from the largest plane: {:.3f} {:.3f} {:.3f}", up.x(), up.y(), up.z());
    }
    const sf::Frame frame(up);
    std::vector<std::vector<sf::Surface>> per_scan(scans.size());
    std::vector<sf::ScanReport> reports(scans.size());
    tbb::parallel_for(std::size_t(0), scans.size(), [&](std::size_t i) {
      per_scan[i] = sf::scan_surfaces(scans[i], frame, p, scan_seed(ctx.seed(), i), int(i), reports[i]);
    });
    std::vector<sf::Surface> all;
    std::size_t lost = 0, out_of_band = 0, sparse = 0, fragments = 0;
    for (std::size_t i = 0; i < scans.size(); ++i) {
      lost += reports[i].lost_cluster_sizes.size(), out_of_band += reports[i].out_of_band, sparse += reports[i].sparse + reports[i].not_from_above;
      fragments += reports[i].fragments;
      for (auto& s : per_scan[i])
        if (!single || !s.fragment) all.push_back(std::move(s));
    }
    const std::size_t found = all.size() - (single ? 0 : fragments);
    const auto surfaces = single ? all : sf::merge_surfaces(std::move(all), frame, p);
    log.info("{} scans: {} surfaces found, {} after merging; {} outside {} to {} m, {} only outlined or not seen from above; {} clusters of 50 to {} points left "
             "out by min_points ({} of them kept as fragments to join a surface)", scans.size(), found, surfaces.size(), out_of_band, p.min_height, p.max_height, sparse, lost,
             p.min_points, single ? 0 : fragments);
    if (surfaces.empty())
      log.warn("no horizontal surface{}: the output holds none", p.height_band ? fmt::format(" between {} and {} m", p.min_height, p.max_height) : std::string());
    for (std::size_t k = 0; k < surfaces.size(); ++k)
      log.info("surface {}: height {:.3f} m, {:.2f} m2 ({:.2f} m2 hull), {} points, {} scans", k, surfaces[k].height, surfaces[k].area,
               surfaces[k].hull_area, surfaces[k].points.size(), surfaces[k].scans.size());

    ctx.write_hdf5("surfaces", "surfaces", 1,
                   [&](semap::H5File& file) { sf::write_surface_file(file, sf::stored_surfaces(surfaces, frame, single, names)); });
    if (ctx.has_output("surface_clouds"))
      ctx.write_directory("surface_clouds", "surface_clouds", 1, [&](const fs::path& dir) {
        for (std::size_t k = 0; k < surfaces.size(); ++k) {
          semap::PointCloud cloud;
          cloud.points = surfaces[k].points;
          cloud.width = std::uint32_t(cloud.points.size());
          char name[32];
          std::snprintf(name, sizeof name, "surface_%03zu.pcd", k);
          semap::write_file_atomically(dir / name, semap::encode_pcd(cloud, semap::PcdFormat::BinaryCompressed));
        }
      });
    if (ctx.has_output("picture")) {
      std::vector<Eigen::Vector2d> background;
      for (const auto& scan : scans)
        for (std::size_t i = 0; i < scan.size(); i += 7)
          if (scan.points[i].allFinite() && (!p.height_band || frame.up.dot(scan.points[i].cast<double>()) < p.max_height))
            background.push_back(frame.level(scan.points[i]));
      const auto png = semap::encode_png(picture(surfaces, background, frame));
      ctx.write_bytes("picture", std::string(png.begin(), png.end()), "surfaces_picture", 1);
    }
  });
}
