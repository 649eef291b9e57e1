#include "registration_metrics.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "semap/common/artifacts.hpp"
#include "evaluate_common.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/text.hpp"

namespace semap::evaluate {

namespace fs = std::filesystem;

namespace {

std::vector<Eigen::Isometry3d> matrices(const H5File& file, const std::string& name) {
  const auto a = file.read<double>(name);
  std::vector<Eigen::Isometry3d> out;
  for (std::size_t i = 0; i + 16 <= a.data.size(); i += 16)
    out.push_back(rigid_from_row_major(std::vector<double>(a.data.begin() + long(i), a.data.begin() + long(i + 16)), file.path().string() + name));
  return out;
}

// Errors of scans 1..n-1 relative to scan 0, against the true relative poses.
ErrorSummary summarise(const std::vector<Eigen::Isometry3d>& estimate, const std::vector<Eigen::Isometry3d>& truth,
                       std::vector<double>* per_scan_cm = nullptr, std::vector<double>* per_scan_deg = nullptr) {
  std::vector<double> cm, deg;
  for (std::size_t i = 1; i < estimate.size(); ++i) {
    const Eigen::Isometry3d e = (truth[0].inverse() * truth[i]).inverse() * (estimate[0].inverse() * estimate[i]);
    cm.push_back(e.translation().norm() * 100);
    deg.push_back(std::abs(std::atan2(e.linear()(1, 0), e.linear()(0, 0))) * 180 / M_PI);
  }
  if (per_scan_cm) {
    *per_scan_cm = cm;
    per_scan_cm->insert(per_scan_cm->begin(), 0.0);
    *per_scan_deg = deg;
    per_scan_deg->insert(per_scan_deg->begin(), 0.0);
  }
  ErrorSummary s;
  s.median_cm = median(cm);
  s.median_deg = median(deg);
  if (!cm.empty()) s.worst_cm = *std::max_element(cm.begin(), cm.end());
  if (!deg.empty()) s.worst_deg = *std::max_element(deg.begin(), deg.end());
  return s;
}

}  // namespace

RegistrationMetrics registration_metrics(const fs::path& poses_path, const fs::path& dataset) {
  const H5File poses = H5File::open_read(poses_path);
  check_schema(poses, "poses");
  RegistrationMetrics m;
  m.label = (poses_path.parent_path().filename() / poses_path.stem()).string();
  m.method = poses.string_attribute("/", "method");
  m.pose_graph = poses.has_attribute("/", "pose_graph") ? poses.string_attribute("/", "pose_graph") : "";
  const auto estimate = matrices(poses, "/map_from_scan"), odometry = matrices(poses, "/odometry");
  const auto names = split(poses.string_attribute("/map_from_scan", "scans"), ',');
  if (names.size() != estimate.size())
    throw InputError(poses_path.string(), "names " + std::to_string(names.size()) + " scans for " + std::to_string(estimate.size()) + " poses");
  m.names = names;
  m.map_from_scan = estimate;
  m.fitness = poses.read<double>("/to_map/fitness").data;
  m.rmse = poses.read<double>("/to_map/rmse").data;
  m.scans = names.size();
  for (const auto r : poses.read<std::int32_t>("/registered").data) m.registered += r != 0;
  const auto converged = poses.read<std::int32_t>("/pairs/converged").data;
  const auto loop = poses.read<std::int32_t>("/pairs/loop").data;
  m.pairs = converged.size();
  for (std::size_t k = 0; k < converged.size(); ++k) {
    m.pairs_converged += converged[k] != 0;
    m.loops_converged += converged[k] != 0 && k < loop.size() && loop[k] != 0;
  }
  if (dataset.empty()) return m;
  m.has_truth = true;
  std::vector<Eigen::Isometry3d> truth;
  for (const auto& name : names) {
    const fs::path file = dataset / "truth" / (name + ".h5");
    if (!fs::is_regular_file(file)) throw InputError(file.string(), "no truth for scan " + name + " of " + poses_path.filename().string());
    const auto pose = H5File::open_read(file).read<double>("/true_pose").data;
    if (pose.size() != 3) throw InputError(file.string(), "/true_pose is not x, y, yaw");
    truth.push_back(planar_isometry(pose[0], pose[1], pose[2]));
  }
  m.odometry = summarise(odometry, truth);
  m.estimate = summarise(estimate, truth, &m.scan_error_cm, &m.scan_error_deg);
  return m;
}

namespace {

// Real scans: the fit of every scan but the first (which anchors the map) and the largest
// difference of a scan's pose (relative to the first scan) from the first run's.
std::string consistency_table(const std::vector<RegistrationMetrics>& runs) {
  std::string out =
      "| run | method | scans registered | fitness median / lowest | inlier RMSE cm median / worst | pose difference from " + runs.front().label +
      " cm / deg (largest) |\n|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    std::vector<double> fitness(r.fitness.begin() + (r.fitness.empty() ? 0 : 1), r.fitness.end());
    std::vector<double> rmse(r.rmse.begin() + (r.rmse.empty() ? 0 : 1), r.rmse.end());
    double cm = 0, deg = 0;
    if (r.names == runs.front().names)
      for (std::size_t i = 1; i < r.map_from_scan.size(); ++i) {
        const Eigen::Isometry3d ours = r.map_from_scan[0].inverse() * r.map_from_scan[i];
        const Eigen::Isometry3d theirs = runs.front().map_from_scan[0].inverse() * runs.front().map_from_scan[i];
        const Eigen::Isometry3d d = theirs.inverse() * ours;
        cm = std::max(cm, d.translation().norm() * 100);
        deg = std::max(deg, std::abs(Eigen::AngleAxisd(d.linear()).angle()) * 180 / M_PI);
      }
    out += fmt::format("| {} | {} | {} / {} | {:.3f} / {:.3f} | {:.2f} / {:.2f} | {} |\n", r.label, r.method, r.registered, r.scans,
                       median(fitness), fitness.empty() ? 0.0 : *std::min_element(fitness.begin(), fitness.end()), median(rmse) * 100,
                       rmse.empty() ? 0.0 : *std::max_element(rmse.begin(), rmse.end()) * 100,
                       r.names == runs.front().names ? fmt::format("{:.2f} / {:.3f}", cm, deg) : std::string("other scans"));
  }
  return out;
}

}  // namespace

std::string registration_table(const std::vector<RegistrationMetrics>& runs) {
  if (runs.empty()) return "";
  if (!runs.front().has_truth) return consistency_table(runs);
  std::string out =
      "| run | method | pose graph | scans registered | pairs converged (loops) | odometry error cm median / worst | deg median / worst "
      "| registered error cm median / worst | deg median / worst |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs)
    out += fmt::format("| {} | {} | {} | {} / {} | {} / {} ({}) | {:.2f} / {:.2f} | {:.2f} / {:.2f} | {:.2f} / {:.2f} | {:.3f} / {:.3f} |\n",
                       r.label, r.method, r.pose_graph, r.registered, r.scans, r.pairs_converged, r.pairs, r.loops_converged,
                       r.odometry.median_cm, r.odometry.worst_cm, r.odometry.median_deg, r.odometry.worst_deg, r.estimate.median_cm,
                       r.estimate.worst_cm, r.estimate.median_deg, r.estimate.worst_deg);
  return out;
}

}  // namespace semap::evaluate
