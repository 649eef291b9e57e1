// semap-evaluate: results against the simulator's truth. Today: registration runs (poses files)
// against their datasets, as one comparison table and per-scan metrics.
#include <nlohmann/json.hpp>

#include "registration_metrics.hpp"
#include "semap/common/error.hpp"
#include "semap/common/stage.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "evaluate",
      "compare registration runs against the simulator's truth: one table, per-scan errors",
      {{"poses", "poses", "a registration run (semap-register's poses); one per run to compare", true, true},
       {"dataset", "dataset", "the simulated dataset of the runs (its truth): one for all, or one per poses in the same order; "
                   "without it (real scans) the table compares the runs' fit and agreement", false, true}},
      {{"report", "evaluation_report", "markdown: the comparison table"},
       {"metrics", "evaluation_metrics", "JSON: the table's figures and every scan's error, per run"}},
      {}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    const auto& poses = ctx.inputs("poses");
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
