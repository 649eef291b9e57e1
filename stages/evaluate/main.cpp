// semap-evaluate: results against the simulator's truth: registration runs (poses files) as one
// comparison table and per-scan metrics; with planes (and fixtures, hypotheses) the
// interpretation of a registered map.
#include <nlohmann/json.hpp>

#include "articulation_metrics.hpp"
#include "interpretation_metrics.hpp"
#include "map_metrics.hpp"
#include "run_report.hpp"
#include "slam_metrics.hpp"
#include "surface_metrics.hpp"
#include "registration_metrics.hpp"
#include "semap/common/error.hpp"
#include "semap/common/stage.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "evaluate",
      "compare registration runs against the simulator's truth: one table, per-scan errors",
      {{"poses", "poses", "a registration run (semap-register's poses); one per run to compare", false, true},
       {"dataset", "dataset",
        "the simulated dataset of the runs (its truth): one for all, or one per poses in the same order; "
        "without it (real scans) the table compares the runs' fit and agreement",
        false, true},
       {"planes", "planes",
        "semap-planes' planes of the run's map: evaluates the interpretation (one poses, one dataset)", false},
       {"fixtures", "fixtures", "with planes: semap-fixtures' handles and knobs", false},
       {"hypotheses", "hypotheses", "with fixtures: semap-fronts' door and drawer hypotheses", false},
       {"articulation", "articulation",
        "semap-interact's articulation models of the dataset's interactions (with --in dataset=)", false},
       {"map", "map",
        "semap-map's map of the run (with one poses and its dataset): objects, extents, parts, the paper's queries",
        false},
       {"surfaces", "surfaces",
        "semap-surfaces' surfaces: against the dataset's truth surfaces (with one poses and its dataset) or a labelled "
        "cloud",
        false},
       {"slam", "slam_poses",
        "semap-slam's trajectory: against the dataset's true drive, beside its odometry (with one dataset)", false},
       {"manifest", "run_manifest",
        "a semap-run manifest: the whole run's report (HTML) from its steps' pictures, evaluations and timings", false},
       {"labelled", "cloud",
        "with surfaces of that one cloud: the cloud with its labels (mOSD: 1-9 the table), the surface the table "
        "labels overlap most against the table",
        false}},
      {{"report", "evaluation_report",
        "markdown: the comparison table (with --in manifest=: the run's HTML report, one self-contained file)"},
       {"metrics", "evaluation_metrics", "JSON: the table's figures and every scan's error, per run"},
       {"picture", "map_picture",
        "PNG, with --in map=: the map's containers, counter tops and tables over the truth's, from above", false}},
      {real_param("handle_match", 0.05, "m",
                  "interpretation: a handle's centre this close to the truth (in the front plane) matches", 0.0, 1.0),
       real_param("knob_match", 0.04, "m", "interpretation: the same for knobs", 0.0, 1.0),
       real_param("plane_margin", 0.05, "m",
                  "interpretation: a plane's centroid this close to a truth surface's box belongs to it", 0.0, 1.0)}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    if (ctx.has_input("articulation")) {
      if (!ctx.has_input("dataset") || ctx.inputs("dataset").size() != 1)
        throw semap::InputError(ctx.input("articulation").string(), "evaluating articulation needs the dataset of its interactions");
      const auto metrics = semap::evaluate::articulation_metrics(ctx.input("articulation"), ctx.inputs("dataset").front());
      ctx.write_bytes("report", semap::evaluate::articulation_report(metrics), "evaluation_report", 1);
      ctx.write_bytes("metrics", metrics.dump(1) + "\n", "evaluation_metrics", 1);
      return;
    }
    if (ctx.has_input("map")) {
      if (!ctx.has_input("poses") || ctx.inputs("poses").size() != 1 || !ctx.has_input("dataset") || ctx.inputs("dataset").size() != 1)
        throw semap::InputError(ctx.input("map").string(), "evaluating a map needs the run's poses and its dataset");
      const semap::evaluate::MapInputs in{ctx.input("map"), ctx.input("poses"), ctx.inputs("dataset").front()};
      const auto metrics = semap::evaluate::map_metrics(in);
      ctx.write_bytes("report", semap::evaluate::map_report(metrics), "evaluation_report", 1);
      if (ctx.has_output("picture")) {
        const auto png = semap::encode_png(semap::evaluate::map_over_truth(in));
        ctx.write_bytes("picture", std::string(png.begin(), png.end()), "map_picture", 1);
      }
      ctx.write_bytes("metrics", metrics.dump(1) + "\n", "evaluation_metrics", 1);
      return;
    }
    if (ctx.has_input("manifest")) {
      nlohmann::json summary;
      std::string html;
      try {
        summary = semap::evaluate::run_summary(ctx.input("manifest"));
        html = semap::evaluate::run_report_html(ctx.input("manifest"), summary);
      } catch (const nlohmann::json::exception& e) {
        // an edited or foreign manifest (or a step's metrics) with values of the wrong kind
        throw semap::InputError(ctx.input("manifest").string(), std::string("is not a semap-run manifest as this build writes it: ") + e.what());
      }
      ctx.write_bytes("report", html, "run_report", 1);
      ctx.write_bytes("metrics", summary.dump(1) + "\n", "evaluation_metrics", 1);
      return;
    }
    if (ctx.has_input("slam")) {
      if (!ctx.has_input("dataset") || ctx.inputs("dataset").size() != 1)
        throw semap::InputError(ctx.input("slam").string(), "evaluating SLAM needs the dataset of its drive (--in dataset=)");
      const auto metrics = semap::evaluate::slam_metrics(ctx.input("slam"), ctx.inputs("dataset").front());
      ctx.write_bytes("report", semap::evaluate::slam_report(metrics), "evaluation_report", 1);
      ctx.write_bytes("metrics", metrics.dump(1) + "\n", "evaluation_metrics", 1);
      return;
    }
    if (ctx.has_input("surfaces")) {
      nlohmann::json metrics;
      if (ctx.has_input("labelled"))
        metrics = semap::evaluate::labelled_surface_metrics(ctx.input("surfaces"), ctx.input("labelled"));
      else if (ctx.has_input("poses") && ctx.inputs("poses").size() == 1 && ctx.has_input("dataset") && ctx.inputs("dataset").size() == 1)
        metrics = semap::evaluate::surface_metrics(ctx.input("surfaces"), ctx.input("poses"), ctx.inputs("dataset").front());
      else
        throw semap::InputError(ctx.input("surfaces").string(), "evaluating surfaces needs the run's poses and its dataset, or --in labelled=CLOUD");
      ctx.write_bytes("report", semap::evaluate::surface_report(metrics), "evaluation_report", 1);
      ctx.write_bytes("metrics", metrics.dump(1) + "\n", "evaluation_metrics", 1);
      return;
    }
    if (!ctx.has_input("poses")) throw semap::InputError("semap-evaluate", "give --in poses= (registration, interpretation) or --in articulation=");
    const auto& poses = ctx.inputs("poses");
    if (ctx.has_input("planes")) {
      if (poses.size() != 1 || !ctx.has_input("dataset") || ctx.inputs("dataset").size() != 1)
        throw semap::InputError(ctx.input("planes").string(), "evaluating planes needs one poses file and its dataset");
      if (ctx.has_input("hypotheses") && !ctx.has_input("fixtures"))
        throw semap::InputError(ctx.input("hypotheses").string(), "evaluating hypotheses needs the fixtures they were grown from");
      semap::evaluate::InterpretationInputs in{poses.front(), ctx.inputs("dataset").front(), ctx.input("planes"),
                                               ctx.has_input("fixtures") ? ctx.input("fixtures") : std::filesystem::path(),
                                               ctx.has_input("hypotheses") ? ctx.input("hypotheses") : std::filesystem::path()};
      semap::evaluate::InterpretationParams params;
      params.handle_match = ctx.config().real("handle_match");
      params.knob_match = ctx.config().real("knob_match");
      params.plane_margin = ctx.config().real("plane_margin");
      const auto metrics = semap::evaluate::interpretation_metrics(in, params);
      ctx.write_bytes("report", semap::evaluate::interpretation_report(metrics), "evaluation_report", 1);
      ctx.write_bytes("metrics", metrics.dump(1) + "\n", "evaluation_metrics", 1);
      return;
    }
    if (ctx.has_input("fixtures") || ctx.has_input("hypotheses"))
      throw semap::InputError(ctx.has_input("fixtures") ? ctx.input("fixtures").string() : ctx.input("hypotheses").string(),
                              "fixtures and hypotheses are evaluated with their planes (--in planes=)");
    const std::vector<std::filesystem::path> datasets = ctx.has_input("dataset") ? ctx.inputs("dataset") : std::vector<std::filesystem::path>{{}};
    if (datasets.size() != 1 && datasets.size() != poses.size())
      throw semap::InputError(datasets.front().string(), "give one dataset for all runs or one per poses file (" + std::to_string(datasets.size()) +
                                                             " datasets for " + std::to_string(poses.size()) + " runs)");
    std::vector<semap::evaluate::RegistrationMetrics> runs;
    nlohmann::json metrics = nlohmann::json::array();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const auto& dataset = datasets.size() == 1 ? datasets.front() : datasets[i];
      runs.push_back(semap::evaluate::registration_metrics(poses[i], dataset));
      const auto& r = runs.back();
      auto summary = [](const semap::evaluate::ErrorSummary& s) {
        return nlohmann::json{{"median_cm", s.median_cm}, {"worst_cm", s.worst_cm}, {"median_deg", s.median_deg}, {"worst_deg", s.worst_deg}};
      };
      nlohmann::json run = {{"run", r.label}, {"poses", poses[i].filename().string()}, {"method", r.method}, {"pose_graph", r.pose_graph},
                            {"scans", r.scans}, {"registered", r.registered}, {"pairs", r.pairs}, {"pairs_converged", r.pairs_converged},
                            {"loops_converged", r.loops_converged}, {"scan_names", r.names}, {"fitness", r.fitness}, {"rmse_m", r.rmse}};
      if (r.has_truth) {
        run["odometry"] = summary(r.odometry);
        run["registered_error"] = summary(r.estimate);
        run["scan_error_cm"] = r.scan_error_cm;
        run["scan_error_deg"] = r.scan_error_deg;
      }
      metrics.push_back(run);
    }
    const std::string report =
        (runs.front().has_truth ? std::string("# Registration against the simulator's truth\n\nErrors of map-from-scan relative to the first scan "
                                              "(which anchors the map); the odometry columns are where the runs started.\n\n")
                                : std::string("# Registration runs compared (no truth)\n\nFitness: share of a scan's points within the overlap "
                                              "radius of the map after registration; RMSE over those points.\n\n")) +
        semap::evaluate::registration_table(runs);
    ctx.write_bytes("report", report, "evaluation_report", 1);
    ctx.write_bytes("metrics", metrics.dump(1) + "\n", "evaluation_metrics", 1);
  });
}
