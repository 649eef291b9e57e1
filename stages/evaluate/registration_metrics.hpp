#pragma once
// Registration against the simulator's truth: for every scan, the error of map-from-scan
// relative to the first scan (which anchors the map), in translation and yaw; the same for the
// odometry guess the scans started from, so each row shows where it began and where it ended.
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace semap::evaluate {

struct ErrorSummary {
  double median_cm = 0, worst_cm = 0, median_deg = 0, worst_deg = 0;
};

struct RegistrationMetrics {
  std::string label;   // the poses file's folder and name without extension
  std::string method;  // the poses file's @method
  std::string pose_graph;
  std::size_t scans = 0, registered = 0;
  std::size_t pairs = 0, pairs_converged = 0, loops_converged = 0;
  bool has_truth = false;
  ErrorSummary odometry, estimate;                    // with truth only
  std::vector<double> scan_error_cm, scan_error_deg;  // per scan (the first: 0), with truth only
  std::vector<std::string> names;
  std::vector<Eigen::Isometry3d> map_from_scan;
  std::vector<double> fitness, rmse;  // per scan against the map (the first scan has none: 0)
};

// Reads a `poses` artifact and, when `dataset` is not empty, the truth of its dataset
// (truth/<scan>.h5 per scan it names).
RegistrationMetrics registration_metrics(const std::filesystem::path& poses, const std::filesystem::path& dataset);

// The comparison table (markdown) of several runs: errors against the truth where there is
// one; without truth (real scans) the fit of each scan and how far each run's poses are from
// the first run's.
std::string registration_table(const std::vector<RegistrationMetrics>& runs);

}  // namespace semap::evaluate
