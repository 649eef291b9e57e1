// semap-nbv: costmaps of where to scan next and the sampled views ranked by reward times
// entropy (Blodow et al. IV-B2,3), with pictures of both.

#include "nbv.hpp"
#include "occupancy.hpp"
#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/stage.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "nbv",
      "next best views: visibility-kernel costmaps over fringe and occupied voxels, navigable cells, sampled views ranked by reward x entropy",
      {{"octree", "octree", "semap-octree's octree (.ot)"}, {"labels", "octree_labels", "semap-octree's fringe voxels"}},
      {{"costmaps", "costmaps", "HDF5: float32 [orientations, ny, nx] fringe, occupied and combined cost; the navigation map"},
       {"views", "views", "HDF5: ranked candidate poses with reward, entropy, score, fringe and occupied voxels seen"},
       {"costmap_picture", "costmap_picture", "PNG: the combined cost per heading (grey: not navigable)", false},
       {"views_picture", "views_picture", "PNG: top-down map, fringe (vermilion), views (best dark blue, top ten light blue)", false}},
      {integer_param("orientations", 8, "bins", "heading bins of the kernel", 1, 72),
       real_param("cell", 0.10, "m", "costmap cell size", 0.01, 1.0),
       real_param("min_distance", 1.0, "m", "the kernel's d_min", 0.0, 20.0),
       real_param("max_distance", 4.0, "m", "the kernel's d_max", 0.1, 20.0),
       real_param("robot_radius", 0.35, "m", "the navigation map's dilation", 0.0, 3.0),
       real_param("robot_height", 1.6, "m", "occupied voxels from 0.1 m up to this block the base", 0.2, 5.0),
       real_param("laser_height", 1.2, "m", "the views' laser height", 0.1, 3.0),
       integer_param("sweeps", 1, "fans", "fans of the laser model per view, turning in place by 360 / sweeps degrees (the paper: one tilting sweep; semap-explore sets the simulated robot's)", 1, 360),
       integer_param("samples", 100, "views", "views sampled with probability proportional to the cost", 1, 100000),
       real_param("max_range", 8.0, "m", "the laser model's range", 0.5, 100.0),
       choice_param("score", "entropy", {"entropy", "fringe", "visible", "unknown", "surface"},
                    "views by reward C x entropy (the paper); by fringe voxels seen with C = C_F (a baseline without the overlap term); by "
                    "min(fringe, occupied voxels the laser model sees) x entropy (the paper's terms, occlusion-aware); or by the unknown "
                    "voxels the laser model's rays cross x the entropy of unknown and occupied seen (volumetric information gain); or the same "
                    "counting only where seen surfaces go on unseen: unknown voxels beside an occupied one, and floor columns with no occupied voxel")}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace nb = semap::nbv;
    const auto& c = ctx.config();
    nb::Params p;
    p.orientations = int(c.integer("orientations"));
    p.cell = c.real("cell");
    p.min_distance = c.real("min_distance");
    p.max_distance = c.real("max_distance");
    p.robot_radius = c.real("robot_radius");
    p.robot_height = c.real("robot_height");
    p.laser_height = c.real("laser_height");
    p.samples = int(c.integer("samples"));
    p.sweeps = int(c.integer("sweeps"));
    p.max_range = c.real("max_range");
    p.score = c.string("score");
    if (p.min_distance >= p.max_distance) throw semap::InputError("nbv.min_distance", "must be below nbv.max_distance");
    const auto tree = semap::octree::read_octree(ctx.input("octree"));
    const semap::H5File labels = semap::H5File::open_read(ctx.input("labels"));
    semap::check_schema(labels, "octree_labels");
    const auto raw = labels.read<double>("/fringe").data;
    std::vector<Eigen::Vector3d> fringe;
    for (std::size_t i = 0; i + 2 < raw.size(); i += 3) fringe.emplace_back(raw[i], raw[i + 1], raw[i + 2]);
    auto& log = semap::log();
    const auto maps = nb::costmaps(*tree, fringe, p);
    std::size_t navigable = 0;
    for (auto n : maps.navigable) navigable += n;
    const auto views = nb::rank_views(*tree, fringe, maps, p, ctx.seed());
    if (fringe.empty()) log.warn("{}: no fringe voxels: nothing new to see, no view ranked", ctx.input("labels").string());
    else if (views.empty()) log.warn("no navigable cell sees fringe and known surface: no view ranked");
    else
      log.info("{} x {} cells ({} navigable), {} fringe voxels; {} views, best at {:.2f} {:.2f} heading {:.0f} deg: reward {:.0f}, entropy {:.2f}, "
               "{} fringe and {} occupied voxels seen",
               maps.nx, maps.ny, navigable, fringe.size(), views.size(), views[0].x, views[0].y, views[0].yaw * 180 / M_PI, views[0].reward,
               views[0].entropy, views[0].fringe_seen, views[0].occupied_seen);
    const std::uint64_t k = std::uint64_t(maps.orientations), ny = std::uint64_t(maps.ny), nx = std::uint64_t(maps.nx);
    ctx.write_hdf5("costmaps", "costmaps", 1, [&](semap::H5File& file) {
      file.write("/fringe_cost", maps.fringe, {k, ny, nx});
      file.write("/occupied_cost", maps.occupied, {k, ny, nx});
      file.write("/cost", maps.cost, {k, ny, nx});
      file.write("/navigable", maps.navigable, {ny, nx});
      file.write("/floor_seen", maps.floor_seen, {ny, nx});
      file.set_attribute("/", "resolution", maps.cell);
      file.set_attribute("/", "origin_x", maps.origin_x);
      file.set_attribute("/", "origin_y", maps.origin_y);
    });
    ctx.write_hdf5("views", "views", 1, [&](semap::H5File& file) {
      std::vector<double> pose, reward, entropy, score;
      std::vector<std::int32_t> fringe_seen, occupied_seen, unknown_seen;
      for (const auto& v : views) {
        pose.insert(pose.end(), {v.x, v.y, v.yaw});
        reward.push_back(v.reward), entropy.push_back(v.entropy), score.push_back(v.score);
        fringe_seen.push_back(v.fringe_seen), occupied_seen.push_back(v.occupied_seen), unknown_seen.push_back(v.unknown_seen);
      }
      const std::uint64_t m = views.size();
      file.write("/pose", pose, {m, 3});
      file.write("/reward", reward, {m});
      file.write("/entropy", entropy, {m});
      file.write("/score", score, {m});
      file.write("/fringe_seen", fringe_seen, {m});
      file.write("/occupied_seen", occupied_seen, {m});
      file.write("/unknown_seen", unknown_seen, {m});  // 0 unless nbv.score is unknown or surface
    });
    auto png = [](const semap::Image& image) {
      const auto bytes = semap::encode_png(image);
      return std::string(bytes.begin(), bytes.end());
    };
    if (ctx.has_output("costmap_picture")) ctx.write_bytes("costmap_picture", png(nb::costmap_picture(maps)), "costmap_picture", 1);
    if (ctx.has_output("views_picture")) ctx.write_bytes("views_picture", png(nb::views_picture(*tree, fringe, maps, views)), "views_picture", 1);
  });
}
