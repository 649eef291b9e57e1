#include "slam.hpp"

#include <ceres/ceres.h>

#include <array>
#include <cmath>
#include <limits>

#include "semap/common/error.hpp"
#include "semap/common/planar_cost.hpp"

namespace semap::slam {

namespace {

using State = std::array<double, 3>;      // x, y, yaw
using LineState = std::array<double, 2>;  // angle, distance

// A line landmark seen from a pose: predicted angle and distance in the base frame against the
// measured ones. `flipped`: the robot is on the far side of the landmark's normal, so it sees the
// line with the opposite normal.
struct LineCost {
  double angle, distance, sigma_angle, sigma_distance;
  bool flipped;
  template <class T>
  bool operator()(const T* pose, const T* line, T* residual) const {
    using std::cos, std::sin;
    T predicted_angle = line[0] - pose[2];
    T predicted_distance = line[1] - (pose[0] * cos(line[0]) + pose[1] * sin(line[0]));
    if (flipped) predicted_angle = predicted_angle + T(M_PI), predicted_distance = -predicted_distance;
    residual[0] = wrapped_angle(predicted_angle - angle) / sigma_angle;
    residual[1] = (predicted_distance - distance) / sigma_distance;
    return true;
  }
};

// Where along a landmark's line (its direction (-sin, cos)) a map point lies.
double along(const Landmark& landmark, const Eigen::Vector2d& p) { return -std::sin(landmark.angle) * p.x() + std::cos(landmark.angle) * p.y(); }

// The landmark's line as the robot at `pose` would measure it, and whether that is flipped.
struct Predicted {
  double angle, distance;
  bool flipped;
};
Predicted predict(const Landmark& landmark, const Pose2d& pose) {
  double angle = landmark.angle - pose.yaw;
  double distance = landmark.distance - (pose.x * std::cos(landmark.angle) + pose.y * std::sin(landmark.angle));
  const bool flipped = distance < 0;
  if (flipped) angle += M_PI, distance = -distance;
  return {wrap_angle(angle), distance, flipped};
}

Pose2d compose(const Pose2d& a, double dx, double dy, double dyaw) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * dx - s * dy, a.y + s * dx + c * dy, wrap_angle(a.yaw + dyaw)};
}

// The motion from odometry sample k-1 to k in the frame of k-1, with its standard deviations.
PlanarMotionCost odometry_step(const std::vector<Pose2d>& odometry, std::size_t k, const SlamParams& p) {
  const Pose2d& a = odometry[k - 1];
  const Pose2d& b = odometry[k];
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const double dx = c * (b.x - a.x) + s * (b.y - a.y), dy = -s * (b.x - a.x) + c * (b.y - a.y);
  const double dyaw = wrap_angle(b.yaw - a.yaw), driven = std::hypot(dx, dy);
  return {dx, dy, dyaw, std::max(p.odometry_min_xy, p.odometry_trans_sigma * driven),
          std::max(p.odometry_min_yaw, p.odometry_rot_sigma * std::abs(dyaw) + p.odometry_rot_per_m * driven)};
}

class Graph {
 public:
  Graph(const std::vector<Pose2d>& odometry, const SlamParams& params) : odometry_(odometry), p_(params) {}

  // The best landmark for each feature seen from `pose` (-1: none within the gates).
  std::vector<long> associate(const std::vector<LineFeature>& features, const Pose2d& pose) const {
    std::vector<long> match(features.size(), -1);
    for (std::size_t f = 0; f < features.size(); ++f) {
      const Eigen::Vector2d a = to_map(pose, features[f].start), b = to_map(pose, features[f].end);
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < result.landmarks.size(); ++j) {
        const Landmark& l = result.landmarks[j];
        const Predicted q = predict(l, pose);
        const double d_angle = std::abs(wrap_angle(q.angle - features[f].angle)), d_distance = std::abs(q.distance - features[f].distance);
        if (d_angle > p_.gate_angle || d_distance > p_.gate_distance) continue;
        const double ta = along(l, a), tb = along(l, b);
        if (std::max(ta, tb) < l.lo - p_.gate_overlap || std::min(ta, tb) > l.hi + p_.gate_overlap) continue;
        const double cost = std::pow(d_angle / p_.gate_angle, 2) + std::pow(d_distance / p_.gate_distance, 2);
        if (cost < best) best = cost, match[f] = long(j);
      }
    }
    return match;
  }

  // The pose of sample k against the landmarks as they stand (held) and its odometry step.
  Pose2d refine(std::size_t k, Pose2d pose, const std::vector<LineFeature>& features, const std::vector<long>& match) const {
    ceres::Problem problem;
    State previous{result.trajectory[k - 1].x, result.trajectory[k - 1].y, result.trajectory[k - 1].yaw};
    State state{pose.x, pose.y, pose.yaw};
    std::vector<LineState> lines;
    lines.reserve(features.size());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PlanarMotionCost, 3, 3, 3>(new PlanarMotionCost(odometry_step(odometry_, k, p_))),
                             nullptr, previous.data(), state.data());
    problem.SetParameterBlockConstant(previous.data());
    for (std::size_t f = 0; f < features.size(); ++f) {
      if (match[f] < 0) continue;
      const Landmark& l = result.landmarks[std::size_t(match[f])];
      lines.push_back({l.angle, l.distance});
      problem.AddResidualBlock(line_cost(features[f], predict(l, pose).flipped), new ceres::HuberLoss(p_.huber), state.data(), lines.back().data());
      problem.SetParameterBlockConstant(lines.back().data());
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 20;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable()) return pose;
    return {state[0], state[1], wrap_angle(state[2])};
  }

  void add(std::size_t k, const Pose2d& pose, const std::vector<LineFeature>& features, const std::vector<long>& match) {
    result.trajectory.push_back(pose);
    for (std::size_t f = 0; f < features.size(); ++f) {
      std::size_t j;
      bool flipped = false;
      if (match[f] >= 0) {
        j = std::size_t(match[f]);
        flipped = predict(result.landmarks[j], pose).flipped;
      } else {
        j = result.landmarks.size();
        Landmark l = line_in_map(features[f], pose);
        l.lo = std::numeric_limits<double>::infinity(), l.hi = -l.lo;
        result.landmarks.push_back(l);
      }
      result.observations.push_back({k, j, features[f], flipped});
      extend(result.landmarks[j], result.observations.back());
      ++result.landmarks[j].observations;
    }
  }

  // Every pose (the first held: it anchors the map) and every landmark, all measurements.
  void solve() {
    const std::size_t n = result.trajectory.size();
    std::vector<State> poses(n);
    for (std::size_t k = 0; k < n; ++k) poses[k] = {result.trajectory[k].x, result.trajectory[k].y, result.trajectory[k].yaw};
    std::vector<LineState> lines(result.landmarks.size());
    for (std::size_t j = 0; j < lines.size(); ++j) lines[j] = {result.landmarks[j].angle, result.landmarks[j].distance};
    ceres::Problem problem;
    problem.AddParameterBlock(poses[0].data(), 3);
    for (std::size_t k = 1; k < n; ++k)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PlanarMotionCost, 3, 3, 3>(new PlanarMotionCost(odometry_step(odometry_, k, p_))),
                               nullptr, poses[k - 1].data(), poses[k].data());
    for (const auto& o : result.observations)
      problem.AddResidualBlock(line_cost(o.line, o.flipped), new ceres::HuberLoss(p_.huber), poses[o.sample].data(), lines[o.landmark].data());
    problem.SetParameterBlockConstant(poses[0].data());
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    options.max_num_iterations = p_.max_iterations;
    options.num_threads = 1;  // fixed sums, so byte-identical poses
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    ++result.global_solves;
    result.report = summary.BriefReport();
    if (!summary.IsSolutionUsable()) {
      result.solved = false;
      return;
    }
    for (std::size_t k = 0; k < n; ++k) result.trajectory[k] = {poses[k][0], poses[k][1], wrap_angle(poses[k][2])};
    for (std::size_t j = 0; j < lines.size(); ++j) {
      Landmark& l = result.landmarks[j];
      l.angle = lines[j][0], l.distance = lines[j][1];
      if (l.distance < 0) l.angle += M_PI, l.distance = -l.distance;
      l.angle = wrap_angle(l.angle);
    }
    restate();
  }

  // Landmarks that turn out to be one wall (seen twice before the drift was corrected) become
  // one; returns how many went.
  int merge() {
    int merged = 0;
    for (bool again = true; again;) {
      again = false;
      for (std::size_t i = 0; i < result.landmarks.size() && !again; ++i)
        for (std::size_t j = i + 1; j < result.landmarks.size() && !again; ++j) {
          const Landmark &a = result.landmarks[i], &b = result.landmarks[j];
          if (a.observations == 0 || b.observations == 0) continue;
          if (std::abs(wrap_angle(a.angle - b.angle)) > p_.merge_angle || std::abs(a.distance - b.distance) > p_.merge_distance) continue;
          if (b.hi < a.lo - p_.gate_overlap || b.lo > a.hi + p_.gate_overlap) continue;
          const std::size_t keep = a.observations >= b.observations ? i : j, drop = keep == i ? j : i;
          for (auto& o : result.observations)
            if (o.landmark == drop) o.landmark = keep;
          result.landmarks[keep].observations += result.landmarks[drop].observations;
          result.landmarks[drop].observations = 0;
          ++merged, again = true;
        }
    }
    if (merged == 0) return 0;
    // Renumber without the emptied landmarks.
    std::vector<long> index(result.landmarks.size(), -1);
    std::vector<Landmark> kept;
    for (std::size_t j = 0; j < result.landmarks.size(); ++j)
      if (result.landmarks[j].observations > 0) index[j] = long(kept.size()), kept.push_back(result.landmarks[j]);
    result.landmarks = std::move(kept);
    for (auto& o : result.observations) o.landmark = std::size_t(index[o.landmark]);
    restate();
    result.merged_landmarks += merged;
    return merged;
  }

  SlamResult result;

 private:
  ceres::CostFunction* line_cost(const LineFeature& f, bool flipped) const {
    return new ceres::AutoDiffCostFunction<LineCost, 2, 3, 2>(new LineCost{f.angle, f.distance, p_.line_angle_sigma, p_.line_distance_sigma, flipped});
  }

  void extend(Landmark& l, const Observation& o) const {
    const Pose2d& pose = result.trajectory[o.sample];
    for (const auto& q : {o.line.start, o.line.end}) {
      const double t = along(l, to_map(pose, q));
      l.lo = std::min(l.lo, t), l.hi = std::max(l.hi, t);
    }
  }

  // Sides and extents again from the poses and landmarks as they now stand.
  void restate() {
    for (auto& l : result.landmarks) l.lo = std::numeric_limits<double>::infinity(), l.hi = -l.lo;
    for (auto& o : result.observations) {
      o.flipped = predict(result.landmarks[o.landmark], result.trajectory[o.sample]).flipped;
      extend(result.landmarks[o.landmark], o);
    }
  }

  const std::vector<Pose2d>& odometry_;
  SlamParams p_;
};

}  // namespace

double wrap_angle(double angle) { return std::atan2(std::sin(angle), std::cos(angle)); }

Eigen::Vector2d to_map(const Pose2d& pose, const Eigen::Vector2d& p) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  return {pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y()};
}

Landmark line_in_map(const LineFeature& feature, const Pose2d& pose) {
  Landmark l;
  l.angle = wrap_angle(feature.angle + pose.yaw);
  l.distance = feature.distance + pose.x * std::cos(l.angle) + pose.y * std::sin(l.angle);
  if (l.distance < 0) l.angle = wrap_angle(l.angle + M_PI), l.distance = -l.distance;
  const Eigen::Vector2d a = to_map(pose, feature.start), b = to_map(pose, feature.end);
  l.lo = std::min(along(l, a), along(l, b)), l.hi = std::max(along(l, a), along(l, b));
  return l;
}

SlamResult run_slam(const std::vector<Pose2d>& odometry, const std::vector<std::vector<LineFeature>>& features, const SlamParams& params) {
  if (features.size() != odometry.size()) throw InternalError("slam: features and odometry differ in length");
  Graph graph(odometry, params);
  for (std::size_t k = 0; k < odometry.size(); ++k) {
    Pose2d pose = odometry[0];
    if (k > 0) {
      const PlanarMotionCost step = odometry_step(odometry, k, params);
      pose = compose(graph.result.trajectory[k - 1], step.x, step.y, step.yaw);
    }
    auto match = graph.associate(features[k], pose);
    if (k > 0) {
      bool any = false;
      for (const auto m : match) any = any || m >= 0;
      // Scan to landmarks: the pose moved onto the walls it sees, then matched again from there.
      if (any) {
        pose = graph.refine(k, pose, features[k], match);
        match = graph.associate(features[k], pose);
      }
    }
    graph.add(k, pose, features[k], match);
    const bool last = k + 1 == odometry.size();
    if (!graph.result.landmarks.empty() && ((k + 1) % std::size_t(std::max(1, params.optimise_every)) == 0 || last)) {
      graph.solve();
      if (graph.merge() > 0 && last) graph.solve();
    }
  }
  return graph.result;
}

}  // namespace semap::slam
