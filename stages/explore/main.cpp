// semap-explore: autonomous exploration in simulation (Blodow et al. IV-B), with the simulator
// standing in for the robot. From a random first pose: scan, colourise, preprocess, register,
// octree, plan (one semap-run pipeline per scan, kept in its own folder), then drive to the
// first candidate of the strategy the robot can reach, until few fringe voxels remain or the
// scan budget is spent. Every strategy starts from the same first poses; coverage of the
// scene's surfaces is measured after every scan.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <fstream>
#include <sstream>

#include "coverage.hpp"
#include "dataset_writer.hpp"
#include "path.hpp"
#include "registration_metrics.hpp"
#include "evaluate_common.hpp"
#include "poses.hpp"
#include "raycaster.hpp"
#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/plot.hpp"
#include "semap/common/stage.hpp"
#include "semap/common/subprocess.hpp"
#include "semap/common/text.hpp"
#include "simulate_config.hpp"
#include "strategies.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "explore",
      "exploration loop in simulation: scan, register, octree, next best view, drive; against random, nearest-frontier and most-fringe baselines",
      {{"stages_config", "config", "config file of the loop's stages ([colorize], [preprocess], [register], [octree], [nbv]; [simulate] too unless simulate_config)"},
       {"simulate_config", "config", "config file with the [simulate] section (the kitchen and the sensors), if apart", false},
       {"scene", "urdf", "URDF or xacro scene; absent: the generated kitchen", false}},
      {{"work", "exploration_work", "folder: <strategy>/run_<r>/scan_<k>/, each a semap-run output (kept: a run is inspected and resumed there)", true, false, OutputKind::WorkFolder},
       {"summary", "exploration", "JSON: per strategy and run, every scan's pose, coverage, fringe, distance and registration error; scans to the target"},
       {"picture", "coverage_picture", "PNG: coverage against scans and against distance driven, per strategy", false}},
      {{"strategies", ParamType::String, std::string("nbv,nearest_frontier,random,most_fringe"), "",
        "comma-separated: nbv (the paper), nbv_visible (its terms from what the laser model sees), nbv_unknown (the unknown space the laser model's rays cross), nbv_surface (only the unknown beside seen surfaces), nearest_frontier (Yamauchi 1997), random, most_fringe (no overlap term)", std::nullopt, std::nullopt, {}},
       integer_param("runs", 3, "runs", "runs per strategy, each from its own random first pose (the same for every strategy)", 1, 100),
       integer_param("max_scans", 15, "scans", "the scan budget of a run", 1, 500),
       integer_param("min_fringe", 100, "voxels", "a run ends when fewer fringe voxels remain (the authors' code: 100)", 0, 100000000),
       real_param("target_coverage", 0.95, "share", "the coverage a run is timed to (scans and distance to reach it)", 0.0, 1.0),
       integer_param("kitchen_seed", 1, "seed", "the simulate step's seed (the generated kitchen and the sensor noise)", 0, 1000000000),
       real_param("coverage_spacing", 0.05, "m", "one surface sample per patch this wide", 0.005, 1.0),
       real_param("coverage_max_height", 2.2, "m",
                  "patches above this (the ceiling) are not in the coverage runs are timed on: the octree's fringe band ends here (every surface's share is reported too)",
                  0.1, 100.0),
       real_param("coverage_distance", 0.02, "m", "a registered point this close to the true surface observes its patch", 0.001, 1.0),
       real_param("max_incidence_deg", 75.0, "deg", "beams flatter than this to a surface do not observe it", 1.0, 89.9),
       real_param("view_spacing", 0.5, "m", "spacing of the standpoints the observable patches are found from", 0.05, 5.0),
       real_param("frontier_reach", 0.5, "m", "nearest_frontier: a goal lies this close (sideways) to a fringe voxel", 0.05, 5.0),
       real_param("min_move", 0.5, "m", "views and frontier goals this close to an earlier scan pose are passed over (all strategies but random)", 0.0, 5.0),
       real_param("path_decay", 0.0, "1/m",
                  "next-best-view strategies rank views by score x exp(-path_decay x path driven): long drives bring odometry error; 0: score alone",
                  0.0, 10.0),
       choice_param("guess", "slam", {"slam", "odometry"},
                    "register's initial guesses: slam (semap-slam over the drive between the poses, base laser and wheel odometry, as a robot localises) or odometry (each scan's own noisy pose estimate)"),
       integer_param("max_candidates", 500, "candidates", "candidates tried per choice before the run ends without a reachable one", 1, 1000000)}};
  return s;
}

std::string pose_line(const semap::explore::Pose& p) {
  std::ostringstream out;
  out.precision(17);
  out << p.x << ' ' << p.y << ' ' << p.yaw * 180 / M_PI << '\n';
  return out.str();
}

std::string quoted(const fs::path& p) { return json(p.string()).dump(); }

// One scan's two pipelines. The new pose alone through simulate (at its index, so its scan is
// the one a dataset of all the poses would hold), colorize and preprocess; then every scan so
// far through register, octree and nbv. semap-run keeps what is up to date: a rerun resumes.
std::string scan_pipeline(const fs::path& stages_config, const fs::path& simulate_config, const std::optional<fs::path>& scene,
                          std::int64_t kitchen_seed, int index, const fs::path& pose_file) {
  std::ostringstream t;
  t << "# Written by semap-explore: the new scan of an exploration run.\n[pipeline]\nname = \"explore_scan\"\nconfig = " << quoted(stages_config)
    << "\n\n[[steps]]\nname = \"simulate\"\nstage = \"simulate\"\nconfig = " << quoted(simulate_config) << "\nseed = " << kitchen_seed
    << "\nset = [\"simulate.interactions=0\", \"simulate.drive=false\", \"simulate.first_scan_index=" << index << "\"]\nin = { poses = "
    << quoted(pose_file) << (scene ? ", scene = " + quoted(*scene) : "") << " }\nout = { dataset = \"dataset\" }\n\n"
    << "[[steps]]\nname = \"colorize\"\nstage = \"colorize\"\nin = { dataset = \"dataset\" }\nout = { clouds = \"colourised\" }\n\n"
    << "[[steps]]\nname = \"preprocess\"\nstage = \"preprocess\"\nin = { clouds = \"colourised\" }\nout = { clouds = \"preprocessed\" }\n";
  return t.str();
}

// The planner's laser model is the simulated robot's: its sweeps per pose and its height.
// With SLAM's guesses, semap-slam reads the drive (dataset/path.h5) first.
std::string map_pipeline(const fs::path& stages_config, const std::string& nbv_score, const semap::simulate::LaserParams& laser, bool slam_guess) {
  std::ostringstream t;
  t << "# Written by semap-explore: every scan of the run so far into the map and the next views.\n[pipeline]\nname = \"explore_map\"\nconfig = "
    << quoted(stages_config) << "\n\n";
  if (slam_guess) t << "[[steps]]\nname = \"slam\"\nstage = \"slam\"\nin = { dataset = \"dataset\" }\nout = { poses = \"slam/poses.h5\" }\n\n";
  t << "[[steps]]\nname = \"register\"\nstage = \"register\"\nin = { dataset = \"dataset\", clouds = \"preprocessed\""
    << (slam_guess ? ", initial = \"slam/poses.h5\"" : "") << " }\n"
    << "out = { poses = \"registration/poses.h5\", cloud = \"registration/map.pcd\" }\n\n"
    << "[[steps]]\nname = \"octree\"\nstage = \"octree\"\nin = { dataset = \"dataset\", poses = \"registration/poses.h5\" }\n"
    << "out = { octree = \"octree/map.ot\", labels = \"octree/labels.h5\" }\n\n"
    << "[[steps]]\nname = \"nbv\"\nstage = \"nbv\"\nset = [\"nbv.sweeps=" << laser.sweeps << "\", \"nbv.laser_height=" << laser.mount.z() << "\""
    << (nbv_score.empty() ? "" : ", \"nbv.score=" + nbv_score + "\"") << "]\n"
    << "in = { octree = \"octree/map.ot\", labels = \"octree/labels.h5\" }\n"
    << "out = { costmaps = \"octree/costmaps.h5\", views = \"octree/views.h5\", views_picture = \"octree/views.png\" }\n";
  return t.str();
}

// `to` holds (hard links to) the files of every `from` folder; what else it held goes.
void gather(const std::vector<fs::path>& from, const fs::path& to) {
  fs::remove_all(to);
  fs::create_directories(to);
  for (const auto& folder : from)
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (!entry.is_regular_file() || entry.path().filename() == "provenance.toml") continue;
      std::error_code error;
      fs::create_hard_link(entry.path(), to / entry.path().filename(), error);
      if (error) fs::copy_file(entry.path(), to / entry.path().filename());
    }
}

void run_pipeline(const fs::path& runner, const fs::path& pipeline, const fs::path& out, int threads) {
  semap::ProcessOptions options;
  options.capture_output = true;
  const auto result = semap::run_process({runner.string(), pipeline.string(), "--out", out.string(), "--threads", std::to_string(threads)}, options);
  if (result.exit_code == 0) return;
  const std::string& err = result.stderr_text;
  const std::string why = pipeline.string() + ": " + semap::one_line(err.substr(err.size() > 600 ? err.size() - 600 : 0));
  if (result.exit_code == semap::kExitBadInput) throw semap::InputError(why, "a step refused its input");
  throw semap::InternalError("pipeline failed (exit " + std::to_string(result.exit_code) + "): " + why);
}

// Registered points of the map cloud, in the world.
std::vector<Eigen::Vector3f> world_points(const fs::path& cloud, const Eigen::Isometry3d& world_from_map) {
  const auto map = semap::read_pcd(cloud);
  std::vector<Eigen::Vector3f> out;
  out.reserve(map.points.size());
  const Eigen::Isometry3f w = world_from_map.cast<float>();
  for (const auto& p : map.points) out.push_back(w * p);
  return out;
}

struct ScanRecord {
  semap::explore::Pose pose;  // world
  double coverage = 0, coverage_all = 0, distance = 0;  // coverage: up to coverage_max_height; all: the ceiling too
  std::size_t fringe = 0;
  bool registered = false;
  double error_cm = 0, worst_error_cm = 0;
  std::string chosen_by;
};

json to_json(const ScanRecord& r) {
  return {{"pose", {r.pose.x, r.pose.y, r.pose.yaw * 180 / M_PI}}, {"coverage", r.coverage}, {"coverage_all_surfaces", r.coverage_all}, {"distance_m", r.distance}, {"fringe_voxels", r.fringe},
          {"registered", r.registered}, {"error_cm", r.error_cm}, {"worst_error_cm", r.worst_error_cm}, {"chosen_by", r.chosen_by}};
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace sim = semap::simulate;
    namespace ex = semap::explore;
    const auto& c = ctx.config();
    std::vector<ex::Strategy> strategies;
    for (auto name : semap::split(c.string("strategies"), ',')) {
      name.erase(0, name.find_first_not_of(' '));
      name.erase(name.find_last_not_of(' ') + 1);
      strategies.push_back(ex::parse_strategy(name));
    }
    if (strategies.empty()) throw semap::InputError("explore.strategies", "names no strategy");
    const fs::path stages_config = fs::absolute(ctx.input("stages_config"));
    const fs::path simulate_config = ctx.has_input("simulate_config") ? fs::absolute(ctx.input("simulate_config")) : stages_config;
    const std::optional<fs::path> scene_file = ctx.has_input("scene") ? std::optional<fs::path>(fs::absolute(ctx.input("scene"))) : std::nullopt;
    const auto simulate = semap::load_config(simulate_config, "simulate", sim::simulate_params(), {});
    const std::int64_t kitchen_seed = c.integer("kitchen_seed");

    // The robot's world: the same scene semap-simulate builds, where it fits, the surfaces to cover.
    const sim::Scene scene = sim::scene_from_config(simulate, scene_file, std::uint64_t(kitchen_seed));
    const sim::RayCaster caster(scene);
    const sim::ScanParams scan = sim::scan_params(simulate);
    const sim::PathParams drive_params = sim::path_params(simulate);
    const bool slam_guess = c.string("guess") == "slam";
    const sim::FloorGrid grid = sim::floor_grid(scene);
    const auto fits = sim::clearance_mask(grid, simulate.real("clearance"));
    ex::CoverageParams cover;
    cover.spacing = c.real("coverage_spacing");
    cover.distance = c.real("coverage_distance");
    cover.max_incidence_deg = c.real("max_incidence_deg");
    cover.view_spacing = c.real("view_spacing");
    cover.max_height = c.real("coverage_max_height");
    // The main free area: the largest set of cells where the robot fits, connected.
    std::vector<std::uint8_t> reachable;
    std::size_t reachable_count = 0;
    {
      std::vector<std::uint8_t> left = fits;
      for (int y = 0; y < grid.ny; ++y)
        for (int x = 0; x < grid.nx; ++x) {
          if (!left[std::size_t(y) * std::size_t(grid.nx) + std::size_t(x)]) continue;
          auto part = ex::reachable_cells(grid, fits, grid.origin + Eigen::Vector2d((x + 0.5) * grid.resolution, (y + 0.5) * grid.resolution));
          std::size_t n = 0;
          for (std::size_t i = 0; i < part.size(); ++i)
            if (part[i]) ++n, left[i] = 0;
          if (n > reachable_count) reachable_count = n, reachable = std::move(part);
        }
    }
    if (reachable_count == 0) throw semap::InputError(simulate_config.string(), "the robot fits nowhere in the scene (simulate.clearance too large?)");
    const auto samples = ex::sample_surfaces(scene, caster, scan.laser, grid, reachable, cover, semap::simulate::stream_seed(ctx.seed(), 0xc0e));
    auto& log = semap::log();
    log.info("scene {}: {:.1f} m2 of surfaces, {} patches of {:.0f} cm, {} observable from the {} cells the robot can reach, {} of them up to {:.2f} m",
             scene.name, samples.area, samples.points.size(), cover.spacing * 100, samples.observable_count, reachable_count, samples.observable_in_band,
             cover.max_height);
    if (samples.observable_in_band == 0) throw semap::InputError(simulate_config.string(), "no surface up to explore.coverage_max_height is observable from where the robot fits");

    auto cell_centre = [&](std::size_t i) {
      return Eigen::Vector2d(grid.origin.x() + (double(i % std::size_t(grid.nx)) + 0.5) * grid.resolution,
                             grid.origin.y() + (double(i / std::size_t(grid.nx)) + 0.5) * grid.resolution);
    };
    auto fits_at = [&](const Eigen::Vector2d& p) {
      const int x = int(std::floor((p.x() - grid.origin.x()) / grid.resolution)), y = int(std::floor((p.y() - grid.origin.y()) / grid.resolution));
      return x >= 0 && y >= 0 && x < grid.nx && y < grid.ny && reachable[std::size_t(y) * std::size_t(grid.nx) + std::size_t(x)];
    };
    auto path_length = [](const std::vector<Eigen::Vector2d>& path) {
      double length = 0;
      for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
      return length;
    };

    const fs::path work = fs::absolute(ctx.output("work"));  // the scans' pipelines run from their own folders
    fs::create_directories(work);
    const fs::path runner = semap::executable_directory() / "semap-run";
    ex::StrategyParams strategy_params;
    strategy_params.frontier_reach = c.real("frontier_reach");
    strategy_params.min_move = c.real("min_move");
    strategy_params.path_decay = c.real("path_decay");
    const int runs = int(c.integer("runs")), max_scans = int(c.integer("max_scans"));
    const double target = c.real("target_coverage");
    json summary = {{"scene", scene.name}, {"surface_area_m2", samples.area}, {"patches", samples.points.size()},
                    {"observable_patches", samples.observable_count},
                    {"observable_patches_up_to_max_height", samples.observable_in_band}, {"coverage_max_height_m", cover.max_height}, {"target_coverage", target}, {"max_scans", max_scans},
                    {"min_fringe", c.integer("min_fringe")}, {"strategies", json::object()}};
    std::vector<std::vector<std::vector<ScanRecord>>> all(strategies.size());

    for (int r = 0; r < runs; ++r) {
      // The run's first pose: random where the robot fits, the same for every strategy.
      semap::Rng first_rng(semap::simulate::stream_seed(ctx.seed(), 0xf157, std::uint64_t(r)));
      std::vector<std::size_t> cells;
      for (std::size_t i = 0; i < reachable.size(); ++i)
        if (reachable[i]) cells.push_back(i);
      const Eigen::Vector2d start = cell_centre(cells[std::size_t(first_rng.below(cells.size()))]);
      const ex::Pose first{start.x(), start.y(), first_rng.uniform(-M_PI, M_PI)};
      for (std::size_t s = 0; s < strategies.size(); ++s) {
        const std::string name = ex::to_string(strategies[s]);
        semap::Rng rng(semap::simulate::stream_seed(ctx.seed(), 0x5ca7, std::uint64_t(r), s));
        std::vector<ScanRecord> records;
        std::vector<ex::Pose> poses{first};
        std::string chosen_by = "random first pose", stop = "scan budget spent";
        double distance = 0;
        for (int k = 1; k <= max_scans; ++k) {
          char folder[32];
          std::snprintf(folder, sizeof folder, "scan_%03d", k);
          const fs::path dir = work / name / ("run_" + std::to_string(r)) / folder;
          fs::create_directories(dir);
          semap::write_file_atomically(dir / "pose.txt", pose_line(poses.back()));
          semap::write_file_atomically(dir / "scan.toml", scan_pipeline(stages_config, simulate_config, scene_file, kitchen_seed, k - 1, dir / "pose.txt"));
          run_pipeline(runner, dir / "scan.toml", dir / "scan", ctx.threads());
          std::vector<fs::path> raw, truth, clouds;
          for (int j = 1; j <= k; ++j) {
            char earlier[32];
            std::snprintf(earlier, sizeof earlier, "scan_%03d", j);
            const fs::path e = dir.parent_path() / earlier / "scan";
            raw.push_back(e / "dataset/scans"), truth.push_back(e / "dataset/truth"), clouds.push_back(e / "preprocessed");
          }
          gather(raw, dir / "map/dataset/scans");
          gather(truth, dir / "map/dataset/truth");
          gather(clouds, dir / "map/preprocessed");
          const std::string score = strategies[s] == ex::Strategy::MostFringe            ? "fringe"
                                    : strategies[s] == ex::Strategy::VisibleNextBestView ? "visible"
                                    : strategies[s] == ex::Strategy::UnknownNextBestView ? "unknown"
                                    : strategies[s] == ex::Strategy::SurfaceNextBestView ? "surface"
                                                                                         : "";
          if (slam_guess) {
            // The drive from the first pose through every pose so far (the same noise as a
            // dataset simulated with its drive), after the truth folder is gathered.
            std::vector<sim::Pose2> driven;
            for (const auto& p : poses) driven.push_back({p.x, p.y, p.yaw});
            const auto drive = sim::drive_through(scene, caster, driven, drive_params, std::uint64_t(kitchen_seed));
            sim::write_path(dir / "map/dataset/path.h5", dir / "map/dataset/truth/path.h5", drive, drive_params, ctx.provenance("laser_path", 1),
                            ctx.provenance("path_truth", 1));
          }
          semap::write_file_atomically(dir / "map.toml", map_pipeline(stages_config, score, scan.laser, slam_guess));
          run_pipeline(runner, dir / "map.toml", dir / "map", ctx.threads());
          // What this scan brought: coverage, fringe left, the new scan's registration.
          const fs::path poses_file = dir / "map/registration/poses.h5", dataset = dir / "map/dataset";
          const auto metrics = semap::evaluate::registration_metrics(poses_file, dataset);
          const auto registered = semap::H5File::open_read(poses_file).read<std::int32_t>("/registered").data;
          const Eigen::Isometry3d world_from_map = semap::evaluate::world_from_map(poses_file, dataset);
          ScanRecord record;
          record.pose = poses.back();
          record.distance = distance;
          record.chosen_by = chosen_by;
          const auto covered = ex::coverage(samples, world_points(dir / "map/registration/map.pcd", world_from_map), cover);
          record.coverage = covered.in_band;
          record.coverage_all = covered.all_surfaces;
          const auto fringe = ex::read_fringe(dir / "map/octree/labels.h5");
          record.fringe = fringe.size();
          record.registered = !registered.empty() && registered.back() != 0;
          record.error_cm = metrics.scan_error_cm.empty() ? 0 : metrics.scan_error_cm.back();
          for (double e : metrics.scan_error_cm) record.worst_error_cm = std::max(record.worst_error_cm, e);
          records.push_back(record);
          log.info("{} run {} scan {}: coverage {:.1f} %, {} fringe voxels, {:.1f} m driven, new scan {} ({:.1f} cm off)", name, r, k,
                   100 * record.coverage, record.fringe, distance, record.registered ? "registered" : "not registered", record.error_cm);
          if (std::int64_t(record.fringe) < c.integer("min_fringe")) {
            stop = "fewer than " + std::to_string(c.integer("min_fringe")) + " fringe voxels";
            break;
          }
          if (k == max_scans) break;
          // The next pose: the strategy's first candidate the robot can drive to.
          const auto nav = ex::read_navigation(dir / "map/octree/costmaps.h5");
          const Eigen::Isometry3d map_from_world = world_from_map.inverse();
          const Eigen::Vector3d here = map_from_world * Eigen::Vector3d(poses.back().x, poses.back().y, 0);
          const auto distances = ex::path_distances(nav, here.head<2>());
          std::vector<ex::Pose> earlier_in_map;
          for (const auto& p : poses) {
            const Eigen::Vector3d m = map_from_world * Eigen::Vector3d(p.x, p.y, 0);
            earlier_in_map.push_back({m.x(), m.y(), 0});
          }
          const auto options_ranked = ex::candidates(strategies[s], nav, distances, dir / "map/octree/views.h5", fringe, earlier_in_map, strategy_params, rng);
          bool moved = false;
          int tried = 0;
          for (const auto& candidate : options_ranked) {
            if (++tried > c.integer("max_candidates")) break;
            const Eigen::Vector3d w = world_from_map * Eigen::Vector3d(candidate.pose.x, candidate.pose.y, 0);
            if (!fits_at(w.head<2>())) continue;  // the map thought there was room; the robot finds none
            const auto path = sim::plan_path(grid, fits, Eigen::Vector2d(poses.back().x, poses.back().y), w.head<2>());
            if (path.empty()) continue;
            const double yaw = candidate.pose.yaw + std::atan2(world_from_map.linear()(1, 0), world_from_map.linear()(0, 0));
            poses.push_back({w.x(), w.y(), std::remainder(yaw, 2 * M_PI)});
            distance += path_length(path);
            chosen_by = candidate.why;
            moved = true;
            break;
          }
          if (!moved) {
            stop = options_ranked.empty() ? "no candidate on the navigation map" : "no candidate the robot could drive to";
            break;
          }
        }
        json run = {{"run", r}, {"first_pose", {first.x, first.y, first.yaw * 180 / M_PI}}, {"stop", stop}, {"scans", json::array()}};
        for (const auto& rec : records) run["scans"].push_back(to_json(rec));
        // The first scan at the target (null if none), by either share.
        auto first_at_target = [&](double ScanRecord::*share) {
          const auto at = std::find_if(records.begin(), records.end(), [&](const ScanRecord& rec) { return rec.*share >= target; });
          return at == records.end() ? std::optional<std::size_t>() : std::optional<std::size_t>(std::size_t(at - records.begin()));
        };
        const auto reached = first_at_target(&ScanRecord::coverage), reached_all = first_at_target(&ScanRecord::coverage_all);
        run["scans_to_target"] = reached ? json(*reached + 1) : json(nullptr);
        run["scans_to_target_all_surfaces"] = reached_all ? json(*reached_all + 1) : json(nullptr);
        run["distance_to_target_m"] = reached ? json(records[*reached].distance) : json(nullptr);
        summary["strategies"][name]["runs"].push_back(run);
        all[s].push_back(records);
        log.info("{} run {}: {} scans, coverage {:.1f} %, stop: {}", name, r, records.size(), 100 * records.back().coverage, stop);
      }
    }
    // Per strategy: scans to the target (mean over the runs that reached it), final coverage,
    // registration (every scan within 2 cm?).
    for (std::size_t s = 0; s < strategies.size(); ++s) {
      json& st = summary["strategies"][ex::to_string(strategies[s])];
      double scans_sum = 0, final_sum = 0, distance_sum = 0, worst = 0;
      double scans_sum_all = 0;
      int reached = 0, reached_all = 0, scans_total = 0, within = 0;
      for (const auto& j : st["runs"]) {
        if (!j["scans_to_target"].is_null()) ++reached, scans_sum += j["scans_to_target"].get<double>(), distance_sum += j["distance_to_target_m"].get<double>();
        if (!j["scans_to_target_all_surfaces"].is_null()) ++reached_all, scans_sum_all += j["scans_to_target_all_surfaces"].get<double>();
      }
      for (const auto& records : all[s]) {
        final_sum += records.back().coverage;
        for (const auto& rec : records) {
          ++scans_total;
          within += rec.error_cm <= 2.0 && (rec.registered || &rec == &records.front());
          worst = std::max(worst, rec.error_cm);
        }
      }
      st["runs_reaching_target"] = reached;
      st["mean_scans_to_target"] = reached > 0 ? json(scans_sum / reached) : json(nullptr);
      st["mean_distance_to_target_m"] = reached > 0 ? json(distance_sum / reached) : json(nullptr);
      st["runs_reaching_target_all_surfaces"] = reached_all;
      st["mean_scans_to_target_all_surfaces"] = reached_all > 0 ? json(scans_sum_all / reached_all) : json(nullptr);
      st["mean_final_coverage"] = final_sum / double(all[s].size());
      st["scans_registered_within_2cm"] = within;
      st["scans"] = scans_total;
      st["worst_scan_error_cm"] = worst;
    }
    ctx.write_bytes("summary", summary.dump(2) + "\n", "exploration", 1);
    ctx.describe_directory("work", "exploration_work", 1);
    if (ctx.has_output("picture")) {
      semap::Chart by_scans{fmt::format("Coverage of the observable surfaces up to {:.1f} m", cover.max_height), "scans", "coverage (%)", 0, double(max_scans), 0, 100, {}, {100 * target}};
      semap::Chart by_distance{"The same against the path driven", "distance driven (m)", "coverage (%)", 0, 1, 0, 100, {}, {100 * target}};
      for (std::size_t s = 0; s < strategies.size(); ++s) {
        const std::uint32_t colour = semap::palette_colour(s);
        // Each run thin; the mean over runs thick (a run that stopped keeps its last value).
        std::vector<double> mean(std::size_t(max_scans), 0.0);
        for (const auto& records : all[s]) {
          semap::Curve scans_curve{"", colour, {}, {}, 1}, distance_curve{"", colour, {}, {}, 1};
          for (std::size_t i = 0; i < records.size(); ++i) {
            scans_curve.x.push_back(double(i + 1)), scans_curve.y.push_back(100 * records[i].coverage);
            distance_curve.x.push_back(records[i].distance), distance_curve.y.push_back(100 * records[i].coverage);
            by_distance.x_max = std::max(by_distance.x_max, records[i].distance);
          }
          for (std::size_t i = 0; i < mean.size(); ++i) mean[i] += 100 * records[std::min(i, records.size() - 1)].coverage / double(all[s].size());
          by_scans.curves.push_back(scans_curve);
          distance_curve.label = &records == &all[s].front() ? ex::to_string(strategies[s]) : "";
          distance_curve.thickness = 2;
          by_distance.curves.push_back(distance_curve);
        }
        semap::Curve mean_curve{ex::to_string(strategies[s]) + " (mean of " + std::to_string(all[s].size()) + ")", colour, {}, mean, 3};
        for (std::size_t i = 0; i < mean.size(); ++i) mean_curve.x.push_back(double(i + 1));
        by_scans.curves.push_back(mean_curve);
      }
      by_distance.x_max = std::ceil(by_distance.x_max + 0.5);
      const auto image = semap::side_by_side({semap::line_chart(by_scans, 640, 440), semap::line_chart(by_distance, 640, 440)});
      const auto png = semap::encode_png(image);
      ctx.write_bytes("picture", std::string(png.begin(), png.end()), "coverage_picture", 1);
    }
  });
}
