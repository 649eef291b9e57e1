#include "register.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>

#include "semap/common/error.hpp"

namespace semap::register_scans {

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& transform) {
  PointCloud out = cloud;
  const Eigen::Isometry3f t = transform.cast<float>();
  for (auto& p : out.points) p = t * p;
  for (auto& n : out.normals) n = t.linear() * n;
  out.sensor_origin = t * cloud.sensor_origin;
  return out;
}

namespace {

std::map<std::uint32_t, std::vector<std::size_t>> points_by_sweep(const PointCloud& scan) {
  std::map<std::uint32_t, std::vector<std::size_t>> by_sweep;
  if (scan.flags.size() != scan.size()) return by_sweep;
  for (std::size_t i = 0; i < scan.size(); ++i) by_sweep[sweep_of(scan.flags[i])].push_back(i);
  return by_sweep;
}

double angle_deg(const Eigen::Isometry3d& t) { return std::abs(Eigen::AngleAxisd(t.linear()).angle()) * 180 / M_PI; }

}  // namespace

LocalResult align_sweeps(const PointCloud& scan, const PairwiseParams& params) {
  LocalResult result;
  const auto by_sweep = points_by_sweep(scan);
  result.sweeps = by_sweep.size();
  if (by_sweep.size() < 2) return result;
  // Turning in place changes the heading only, by a little: near correspondences, and for
  // the planar methods the yaw alone.
  PairwiseParams local = params;
  local.icp.yaw_only = true;
  local.icp.start_distance = params.icp.overlap_radius;
  PointCloud aligned = scan.subset(by_sweep.begin()->second);
  result.scan_from_sweep[by_sweep.begin()->first] = Eigen::Isometry3d::Identity();
  for (auto it = std::next(by_sweep.begin()); it != by_sweep.end(); ++it) {
    const PointCloud sweep = scan.subset(it->second);
    const PairResult pair = align_pair(aligned, sweep, Eigen::Isometry3d::Identity(), local);
    if (!pair.converged) continue;
    const Eigen::Isometry3d& correction = pair.target_from_source;
    ++result.aligned;
    result.largest_correction_deg = std::max(result.largest_correction_deg, angle_deg(correction));
    result.scan_from_sweep[it->first] = correction;
    aligned.append(transformed(sweep, correction));
  }
  return result;
}

PointCloud apply_sweep_corrections(const PointCloud& scan, const LocalResult& local) {
  if (local.scan_from_sweep.empty() || scan.flags.size() != scan.size()) return scan;
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (local.scan_from_sweep.count(sweep_of(scan.flags[i]))) kept.push_back(i);
  PointCloud out = kept.size() == scan.size() ? scan : scan.subset(kept);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Isometry3f t = local.scan_from_sweep.at(sweep_of(out.flags[i])).cast<float>();
    out.points[i] = t * out.points[i];
    if (out.has_normals()) out.normals[i] = t.linear() * out.normals[i];
  }
  return out;
}

std::vector<std::uint64_t> occupied_cells(const PointCloud& cloud, const Eigen::Isometry3d& pose, double cell) {
  std::vector<std::uint64_t> cells;
  cells.reserve(cloud.size());
  const Eigen::Isometry3f t = pose.cast<float>();
  for (const auto& p : cloud.points)
    if (p.allFinite()) cells.push_back(voxel_key(t * p, cell));
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

double cell_overlap(const std::vector<std::uint64_t>& a, const std::vector<std::uint64_t>& b) {
  if (a.empty() || b.empty()) return 0;
  std::size_t common = 0;
  for (auto i = a.begin(), j = b.begin(); i != a.end() && j != b.end();) {
    if (*i < *j) ++i;
    else if (*j < *i) ++j;
    else ++common, ++i, ++j;
  }
  return double(common) / double(std::min(a.size(), b.size()));
}

namespace {

// Whether a scan's correction from its guess fits the stated odometry error: the map frame is
// the first scan's guess, so a scan may be off by its own error and the first's, whose yaw error
// swings the scans far from it by a lever arm.
bool plausible(const Eigen::Isometry3d& result, std::size_t i, const std::vector<Eigen::Isometry3d>& odometry, const RegisterParams& params) {
  if (params.max_correction_sigmas <= 0) return true;
  const Eigen::Isometry3d correction = odometry[i].inverse() * result;
  const double yaw_sigma = params.odometry_sigma_yaw_deg * M_PI / 180;
  const double lever = (odometry[i].translation() - odometry[0].translation()).norm();
  const double k = params.max_correction_sigmas;
  const double max_translation = k * (std::sqrt(2.0) * params.odometry_sigma_xy + yaw_sigma * lever) + 0.05;
  const double max_yaw = k * std::sqrt(2.0) * yaw_sigma + 0.01;
  return correction.translation().norm() <= max_translation && std::abs(Eigen::AngleAxisd(correction.linear()).angle()) <= max_yaw;
}

// Where scan i starts: the registered scan nearest to it in the tour (`before_only`: among the
// earlier ones) carried on by the odometry between the two. The drift of a long tour (80 cm over
// the 32 poses of a flat) then does not enter a guess; only the odometry of one leg does.
Eigen::Isometry3d guess_for(std::size_t i, const std::vector<Eigen::Isometry3d>& odometry,
                            const std::vector<ScanResult>& results, bool before_only) {
  for (std::size_t d = 1; d <= odometry.size(); ++d) {
    if (d <= i && results[i - d].to_map.converged)
      return results[i - d].map_from_scan * odometry[i - d].inverse() * odometry[i];
    if (!before_only && i + d < odometry.size() && results[i + d].to_map.converged)
      return results[i + d].map_from_scan * odometry[i + d].inverse() * odometry[i];
  }
  return odometry[i];
}

// Scan to map, best seen first: the next scan is the one whose guess puts most of it (its 25 cm
// cells) on the map registered so far, ties to the earlier scan; it is aligned from its guess
// against that map. In tour order a scan that faces away from the one before it met a map that
// saw a quarter of it and settled 2 m off (the default kitchen at 50 cm / 10 degrees of
// odometry error, benchmarks/results/register.md); taken later, the map around it has grown. A
// scan that did not converge gets a second try against the map of all the others. A result that
// moves a scan implausibly far from its odometry counts as not converged.
void register_to_map(const std::vector<PointCloud>& sampled, const std::vector<Eigen::Isometry3d>& odometry,
                     const RegisterParams& params, std::vector<ScanResult>& results) {
  constexpr double kOverlapCell = 0.25;
  VoxelSampler map(params.registration_voxel > 0 ? params.registration_voxel : 0.01);
  std::vector<std::uint64_t> map_cells;
  std::vector<bool> tried(sampled.size(), false);
  std::vector<std::size_t> retry;
  for (std::size_t i = 0; i < sampled.size(); ++i) results[i].map_from_scan = odometry[i];
  auto add_to_map = [&](std::size_t i) {
    map.add(transformed(sampled[i], results[i].map_from_scan));
    std::vector<std::uint64_t> cells = occupied_cells(sampled[i], results[i].map_from_scan, kOverlapCell), merged;
    std::set_union(map_cells.begin(), map_cells.end(), cells.begin(), cells.end(), std::back_inserter(merged));
    map_cells.swap(merged);
  };
  if (sampled.empty()) return;
  results[0].to_map.converged = true;
  results[0].to_map.target_from_source = odometry[0];
  tried[0] = true;
  results[0].to_map_order = 0;
  add_to_map(0);
  for (std::size_t step = 1; step < sampled.size(); ++step) {
    std::vector<double> seen(sampled.size(), -1);
    std::vector<Eigen::Isometry3d> guesses(sampled.size());
    tbb::parallel_for(std::size_t(0), sampled.size(), [&](std::size_t j) {
      if (tried[j]) return;
      guesses[j] = guess_for(j, odometry, results, false);
      seen[j] = cell_overlap(occupied_cells(sampled[j], guesses[j], kOverlapCell), map_cells);
    });
    const auto i = std::size_t(std::max_element(seen.begin(), seen.end()) - seen.begin());
    tried[i] = true;
    results[i].to_map_order = int(step);
    results[i].to_map = align_pair(map.cloud(), sampled[i], guesses[i], params.pairwise);
    results[i].to_map.converged =
        results[i].to_map.converged && plausible(results[i].to_map.target_from_source, i, odometry, params);
    // A scan that did not converge keeps its odometry and does not grow the map.
    if (results[i].to_map.converged) {
      results[i].map_from_scan = results[i].to_map.target_from_source;
      add_to_map(i);
    } else {
      retry.push_back(i);
    }
  }
  std::sort(retry.begin(), retry.end());
  for (const std::size_t i : retry) {
    const PairResult again =
        align_pair(map.cloud(), sampled[i], guess_for(i, odometry, results, false), params.pairwise);
    if (!again.converged || !plausible(again.target_from_source, i, odometry, params)) continue;
    results[i].to_map = again;
    results[i].map_from_scan = again.target_from_source;
    add_to_map(i);
  }
}

// Pairs of registered scans that overlap under the current estimates: for each scan, the
// earlier scans sharing the most cells (at most max_pairs_per_scan, at least min_overlap of the
// smaller). A scan that did not register has no estimate to start a pair from: a pair from
// its guess could converge to a wrong place and the graph would carry it into the map.
std::vector<PairEdge> overlapping_pairs(const std::vector<PointCloud>& sampled, const std::vector<ScanResult>& results,
                                        const RegisterParams& params) {
  std::vector<std::vector<std::uint64_t>> cells(sampled.size());
  tbb::parallel_for(std::size_t(0), sampled.size(), [&](std::size_t i) {
    if (results[i].registered) cells[i] = occupied_cells(sampled[i], results[i].map_from_scan, 0.25);
  });
  std::vector<PairEdge> pairs;
  for (std::size_t j = 1; j < sampled.size(); ++j) {
    std::vector<PairEdge> candidates;
    if (!results[j].registered) continue;
    for (std::size_t i = 0; i < j; ++i) {
      if (!results[i].registered) continue;
      const double overlap = cell_overlap(cells[i], cells[j]);
      if (overlap >= params.min_overlap) candidates.push_back({i, j, overlap, i + 1 != j, {}});
    }
    std::stable_sort(candidates.begin(), candidates.end(), [](const PairEdge& a, const PairEdge& b) { return a.overlap > b.overlap; });
    if (candidates.size() > std::size_t(params.max_pairs_per_scan)) candidates.resize(std::size_t(params.max_pairs_per_scan));
    std::sort(candidates.begin(), candidates.end(), [](const PairEdge& a, const PairEdge& b) { return a.target < b.target; });
    pairs.insert(pairs.end(), candidates.begin(), candidates.end());
  }
  return pairs;
}

void solve_pose_graph(const std::vector<PointCloud>& sampled, const std::vector<Eigen::Isometry3d>& odometry,
                      const RegisterParams& params, Registration& out) {
  out.pairs = overlapping_pairs(sampled, out.scans, params);
  // The estimates from the map are good to centimetres: pairs start at the overlap radius.
  PairwiseParams refine = params.pairwise;
  refine.icp.start_distance = params.pairwise.icp.overlap_radius;
  // One tree per scan, not per pair.
  std::vector<std::unique_ptr<KdTree>> trees(sampled.size());
  tbb::parallel_for(std::size_t(0), sampled.size(), [&](std::size_t i) { trees[i] = std::make_unique<KdTree>(sampled[i].points); });
  tbb::parallel_for(std::size_t(0), out.pairs.size(), [&](std::size_t k) {
    PairEdge& e = out.pairs[k];
    const Eigen::Isometry3d guess = out.scans[e.target].map_from_scan.inverse() * out.scans[e.source].map_from_scan;
    e.result = align_pair(sampled[e.target], sampled[e.source], guess, refine, trees[e.target].get());
  });
  const bool planar = is_planar(params.pairwise.method);
  std::vector<PoseGraphEdge> edges;
  const double deg = M_PI / 180;
  for (std::size_t i = 0; i + 1 < odometry.size(); ++i) {
    // Each odometry pose is off by sigma on its own: their difference by sqrt(2) sigma.
    PoseGraphEdge e;
    e.from = i;
    e.to = i + 1;
    e.from_T_to = odometry[i].inverse() * odometry[i + 1];
    e.sigma_xy = std::sqrt(2.0) * std::max(params.odometry_sigma_xy, 1e-4);
    e.sigma_yaw = std::sqrt(2.0) * std::max(params.odometry_sigma_yaw_deg, 0.01) * deg;
    e.sigma_z = 0.01;  // the base stays on the floor
    e.sigma_tilt = 0.5 * deg;
    // Robust too: an odometry error larger than its stated sigma must not drag registered scans.
    e.robust = true;
    edges.push_back(e);
  }
  for (const auto& pair : out.pairs) {
    if (!pair.result.converged) continue;
    PoseGraphEdge e;
    e.from = pair.target;
    e.to = pair.source;
    e.from_T_to = pair.result.target_from_source;
    e.sigma_xy = e.sigma_z = params.pair_sigma_xy;
    e.sigma_yaw = e.sigma_tilt = params.pair_sigma_yaw_deg * deg;
    e.robust = true;
    edges.push_back(e);
  }
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& s : out.scans) poses.push_back(s.map_from_scan);
  out.graph = optimise_pose_graph(poses, edges, 0, planar);
  if (out.graph.solved)
    for (std::size_t i = 0; i < poses.size(); ++i) out.scans[i].map_from_scan = poses[i];
}

}  // namespace

Registration register_poses(const std::vector<PointCloud>& scans, const std::vector<Eigen::Isometry3d>& odometry,
                            const RegisterParams& params) {
  if (scans.size() != odometry.size()) throw InternalError("register: one odometry pose per scan needed");
  Registration out;
  out.scans.resize(scans.size());
  auto clock = std::chrono::steady_clock::now();
  auto lap = [&](const char* step) {
    const auto now = std::chrono::steady_clock::now();
    out.seconds.emplace_back(step, std::chrono::duration<double>(now - clock).count());
    clock = now;
  };
  std::vector<PointCloud> sampled(scans.size());
  // Local level first, on the sampled scans: each scan on its own, so scans run in parallel.
  tbb::parallel_for(std::size_t(0), scans.size(), [&](std::size_t i) {
    sampled[i] = voxel_sample(scans[i], params.registration_voxel);
    if (!params.local_step) return;
    out.scans[i].local = align_sweeps(sampled[i], params.pairwise);
    sampled[i] = apply_sweep_corrections(sampled[i], out.scans[i].local);
  });
  lap("local");
  register_to_map(sampled, odometry, params, out.scans);
  for (auto& s : out.scans) s.registered = s.to_map.converged;
  lap("to_map");
  if (params.pose_graph && scans.size() > 1) {
    solve_pose_graph(sampled, odometry, params, out);
    lap("pairs+graph");
  }
  VoxelSampler map(params.map_voxel, params.map_point_mean ? VoxelSampler::Keep::Mean : VoxelSampler::Keep::First);
  for (std::size_t i = 0; i < scans.size(); ++i)
    if (out.scans[i].registered) map.add(transformed(apply_sweep_corrections(scans[i], out.scans[i].local), out.scans[i].map_from_scan));
  out.map = map.take();
  lap("map");
  return out;
}

}  // namespace semap::register_scans
