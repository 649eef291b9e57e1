// semap-octree: registered scans into an OctoMap occupancy octree by ray casting from each
// sweep's laser centre, and the fringe voxels the next best view looks for (Blodow et al. IV-B1).
#include <sstream>

#include <fmt/format.h>

#include "occupancy.hpp"
#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/memory.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/stage.hpp"
#include "semap/common/text.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "octree",
      "registered scans into an occupancy octree (OctoMap) by ray casting from each sweep's laser centre; fringe voxels: free next to unknown",
      {{"dataset", "dataset", "the scans' raw sweeps with their laser centres"},
       {"poses", "poses", "semap-register's poses of those scans (map from scan)"}},
      {{"octree", "octree", "OctoMap .ot: occupied, free, unknown (opens in octovis)"},
       {"labels", "octree_labels", "HDF5: fringe voxel centres, voxel counts, resolution", false}},
      {real_param("resolution", 0.05, "m", "voxel size (the authors' code: 0.10)", 0.01, 1.0),
       choice_param("method", "semap", {"semap", "octomap"}, "semap: rays cast in parallel, each voxel updated once (same states); octomap: insertPointCloud"),
       integer_param("min_unknown_neighbours", 8, "voxels", "a free voxel with at least this many of its 26 neighbours unknown is fringe", 1, 26),
       real_param("min_height", 0.0, "m", "fringe voxels below this are left out", -10.0, 10.0),
       real_param("max_height", 2.2, "m", "and above this (the ceiling is no fringe)", -10.0, 10.0)}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace oc = semap::octree;
    const auto& c = ctx.config();
    auto& log = semap::log();
    const auto poses_path = ctx.input("poses");
    const semap::ScanPoses poses = semap::read_scan_poses(poses_path);
    const auto& names = poses.names;
    if (c.real("min_height") >= c.real("max_height")) throw semap::InputError("octree.min_height", "must be below octree.max_height");
    octomap::OcTree tree(c.real("resolution"));
    const bool parallel = c.string("method") == "semap";
    std::size_t points = 0, scans = 0;
    std::vector<std::vector<oc::SweepRays>> all;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (!poses.registered[i]) {
        log.warn("{}: not registered, left out", names[i]);
        continue;
      }
      const Eigen::Isometry3d& map_from_scan = poses.map_from_scan[i];
      const semap::RawScan raw = semap::read_raw_scan(ctx.input("dataset") / "scans" / (names[i] + ".h5"), false);
      std::vector<oc::SweepRays> sweeps;
      for (const auto& sweep : raw.sweeps) {
        const Eigen::Isometry3d map_from_sweep = map_from_scan * sweep.base_from_sweep;
        oc::SweepRays rays;
        rays.origin = map_from_sweep * sweep.sensor_origin.cast<double>();
        // OctoMap's 16-bit keys reach 2^15 voxels each way: a scan beyond is no part of this map
        octomap::OcTreeKey key;
        if (!tree.coordToKeyChecked(octomap::point3d(float(rays.origin.x()), float(rays.origin.y()), float(rays.origin.z())), key))
          throw semap::InputError(poses_path.string(), fmt::format("{}'s laser centre ({:.1f}, {:.1f}, {:.1f}) m lies beyond the octree's reach of "
                                                                   "{:.0f} m from the origin at {} m resolution",
                                                                   names[i], rays.origin.x(), rays.origin.y(), rays.origin.z(),
                                                                   32768 * tree.getResolution(), tree.getResolution()));
        rays.points.reserve(sweep.points.size());
        for (const auto& p : sweep.points) rays.points.push_back((map_from_sweep * p.cast<double>()).cast<float>());
        points += rays.points.size();
        sweeps.push_back(std::move(rays));
      }
      all.push_back(std::move(sweeps));
      ++scans;
    }
    if (scans == 0) throw semap::InputError(poses_path.string(), "no registered scan to insert");
    const std::uint64_t needed = oc::insertion_bytes(tree, all);
    semap::require_memory(needed, "octree.resolution",
                          fmt::format("the octree of {} scans ({} points) at {} m", scans, points, tree.getResolution()),
                          "a coarser resolution needs about its cube less");
    log.info("octree memory estimate {:.0f} MB", double(needed) / (1 << 20));
    if (parallel)
      oc::insert_scans(tree, all);
    else
      for (const auto& sweeps : all) oc::insert_scan_octomap(tree, sweeps);
    oc::FringeParams fringe_params;
    fringe_params.min_unknown_neighbours = int(c.integer("min_unknown_neighbours"));
    fringe_params.min_height = c.real("min_height");
    fringe_params.max_height = c.real("max_height");
    const auto fringe = oc::fringe_voxels(tree, fringe_params);
    const auto counts = oc::count_voxels(tree);
    log.info("{} scans, {} points at {} m: {} occupied and {} free voxels, {} fringe voxels in {} to {} m", scans, points, tree.getResolution(),
             counts.occupied, counts.free, fringe.size(), fringe_params.min_height, fringe_params.max_height);
    std::ostringstream ot;
    tree.write(ot);
    ctx.write_bytes("octree", ot.str(), "octree", 1);
    if (ctx.has_output("labels"))
      ctx.write_hdf5("labels", "octree_labels", 1, [&](semap::H5File& file) {
        std::vector<double> centres;
        for (const auto& p : fringe) centres.insert(centres.end(), {p.x(), p.y(), p.z()});
        file.write("/fringe", centres, {fringe.size(), 3});
        file.set_attribute("/", "resolution", tree.getResolution());
        file.set_attribute("/", "occupied_voxels", std::int64_t(counts.occupied));
        file.set_attribute("/", "free_voxels", std::int64_t(counts.free));
        file.set_attribute("/fringe", "min_unknown_neighbours", std::int64_t(fringe_params.min_unknown_neighbours));
        file.set_attribute("/fringe", "height_band", std::to_string(fringe_params.min_height) + "," + std::to_string(fringe_params.max_height));
      });
  });
}
