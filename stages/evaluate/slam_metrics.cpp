#include "slam_metrics.hpp"

#include <fmt/format.h>

#include <cmath>

#include "evaluate_common.hpp"
#include "semap/common/artifacts.hpp"
#include "semap/common/hdf5.hpp"

namespace semap::evaluate {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::vector<double> poses_of(const H5File& file, const std::string& name) {
  const auto a = file.read<double>(name);
  if (a.dims.size() != 2 || a.dim(1) != 3) throw InputError(file.path().string(), name + " is not x, y, yaw per sample");
  return a.data;
}

// Errors of `estimate` against `truth` (x, y, yaw rows) at the given rows.
json errors(const std::vector<double>& estimate, const std::vector<double>& truth, const std::vector<std::size_t>& rows) {
  std::vector<double> cm, deg;
  double squares = 0;
  for (const auto k : rows) {
    const double d = std::hypot(estimate[3 * k] - truth[3 * k], estimate[3 * k + 1] - truth[3 * k + 1]) * 100;
    cm.push_back(d);
    squares += d * d;
    deg.push_back(std::abs(std::remainder(estimate[3 * k + 2] - truth[3 * k + 2], 2 * M_PI)) * 180 / M_PI);
  }
  double mean = 0;
  for (const double v : cm) mean += v / double(cm.size());
  return {{"mean_cm", mean},       {"median_cm", median(cm)}, {"rms_cm", cm.empty() ? 0.0 : std::sqrt(squares / double(cm.size()))},
          {"worst_cm", worst(cm)}, {"final_cm", cm.empty() ? 0.0 : cm.back()}, {"median_deg", median(deg)}, {"worst_deg", worst(deg)}};
}

}  // namespace

json slam_metrics(const fs::path& slam_poses, const fs::path& dataset) {
  const H5File slam = H5File::open_read(slam_poses);
  check_schema(slam, "slam_poses");
  const fs::path path_file = dataset / "path.h5", truth_file = dataset / "truth" / "path.h5";
  const H5File path = H5File::open_read(path_file);
  check_schema(path, "laser_path");
  const H5File truth = H5File::open_read(truth_file);
  check_schema(truth, "path_truth");
  const auto estimate = poses_of(slam, "/trajectory"), odometry = poses_of(path, "/odometry"), true_poses = poses_of(truth, "/true_poses");
  if (estimate.size() != true_poses.size() || odometry.size() != true_poses.size())
    throw InputError(slam_poses.string(), fmt::format("has {} samples where the dataset's drive has {}", estimate.size() / 3, true_poses.size() / 3));
  const std::size_t m = true_poses.size() / 3;
  std::vector<std::size_t> all(m), scans;
  for (std::size_t k = 0; k < m; ++k) all[k] = k;
  for (const auto s : slam.read<std::int64_t>("/scan_sample").data) scans.push_back(std::size_t(s));
  for (const auto s : scans)
    if (s >= m) throw InputError(slam_poses.string(), "a scan_sample is beyond the drive");
  double driven = 0;
  for (std::size_t k = 1; k < m; ++k) driven += std::hypot(true_poses[3 * k] - true_poses[3 * k - 3], true_poses[3 * k + 1] - true_poses[3 * k - 2]);
  json m_json = {{"samples", m},
                 {"scans", scans.size()},
                 {"driven_m", driven},
                 {"mode", slam.string_attribute("/", "mode")},
                 {"fallback", slam.string_attribute("/", "fallback")},
                 {"landmarks", slam.read<std::int32_t>("/landmarks/observations").data.size()},
                 {"observations", slam.read<std::int32_t>("/observations/sample").data.size()},
                 {"slam", errors(estimate, true_poses, all)},
                 {"odometry", errors(odometry, true_poses, all)},
                 {"slam_at_scans", errors(estimate, true_poses, scans)},
                 {"odometry_at_scans", errors(odometry, true_poses, scans)}};
  return m_json;
}

std::string slam_report(const json& m) {
  std::string out = fmt::format(
      "# SLAM against the simulator's truth\n\n{} samples over {:.1f} m driven, {} scan poses; mode {}{}; {} line landmarks, {} line observations. "
      "Position error in the map (both start at the first scan pose's truth).\n\n"
      "| trajectory | where | mean cm | median cm | RMS cm | worst cm | final cm | median deg | worst deg |\n|---|---|---|---|---|---|---|---|---|\n",
      m.at("samples").get<int>(), m.at("driven_m").get<double>(), m.at("scans").get<int>(), m.at("mode").get<std::string>(),
      m.at("fallback").get<std::string>().empty() ? "" : " (" + m.at("fallback").get<std::string>() + ")", m.at("landmarks").get<int>(),
      m.at("observations").get<int>());
  for (const auto& [key, label, where] : std::vector<std::array<std::string, 3>>{
           {"slam", "SLAM", "every sample"}, {"odometry", "odometry", "every sample"}, {"slam_at_scans", "SLAM", "scan poses"}, {"odometry_at_scans", "odometry", "scan poses"}}) {
    const auto& e = m.at(key);
    out += fmt::format("| {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} |\n", label, where, e.at("mean_cm").get<double>(),
                       e.at("median_cm").get<double>(), e.at("rms_cm").get<double>(), e.at("worst_cm").get<double>(), e.at("final_cm").get<double>(),
                       e.at("median_deg").get<double>(), e.at("worst_deg").get<double>());
  }
  return out;
}

}  // namespace semap::evaluate
