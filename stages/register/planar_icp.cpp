#include "planar_icp.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <optional>

#include "semap/common/kdtree.hpp"

namespace semap::register_scans {

Eigen::Isometry3d fit_planar_motion(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (from.empty()) return t;
  Eigen::Vector2d mean_from = Eigen::Vector2d::Zero(), mean_to = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    mean_from += from[i];
    mean_to += to[i];
  }
  mean_from /= double(from.size());
  mean_to /= double(to.size());
  // Closed form in 2D: the angle that best rotates the centred source onto the centred target.
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector2d a = from[i] - mean_from, b = to[i] - mean_to;
    sxx += a.dot(b);
    sxy += a.x() * b.y() - a.y() * b.x();
  }
  const double yaw = std::atan2(sxy, sxx);
  const Eigen::Rotation2Dd rotation(yaw);
  const Eigen::Vector2d translation = mean_to - rotation * mean_from;
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(translation.x(), translation.y(), 0);
  return t;
}

namespace {

// Zhang and Singh's degeneracy test in the plane (ICRA 2016): the horizontal direction the
// correspondences' normals support least, if its support is below `ratio` of the best one's
// (a scan seeing only walls along one direction cannot tell where it is along them).
std::optional<Eigen::Vector2d> weak_direction(const Eigen::Matrix3d& normal_matrix, double ratio) {
  if (ratio <= 0) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(normal_matrix.topLeftCorner<2, 2>());
  if (eigen.eigenvalues()(0) >= ratio * eigen.eigenvalues()(1)) return std::nullopt;
  return Eigen::Vector2d(eigen.eigenvectors().col(0));
}

// The step that solves the normal equations with no motion along `weak`: the guess holds there.
// Turned about the correspondences' centroid, so a turn does not push the scan along `weak`.
// None when the rest is not determined either (no turn information).
std::optional<Eigen::Isometry3d> step_holding(const Eigen::Matrix3d& normal_matrix, const Eigen::Vector3d& normal_rhs, const Eigen::Vector2d& centroid,
                               const Eigen::Vector2d& weak) {
  // About the centroid c the turn's Jacobian is n . perp(x - c) = n . perp(x) - n . perp(c).
  Eigen::Matrix3d about_centroid = Eigen::Matrix3d::Identity();
  about_centroid(2, 0) = centroid.y(), about_centroid(2, 1) = -centroid.x();
  const Eigen::Matrix3d h = about_centroid * normal_matrix * about_centroid.transpose();
  const Eigen::Vector3d g = about_centroid * normal_rhs;
  const Eigen::Vector2d strong(-weak.y(), weak.x());
  Eigen::Matrix<double, 3, 2> basis = Eigen::Matrix<double, 3, 2>::Zero();  // (along strong, turn)
  basis.block<2, 1>(0, 0) = strong;
  basis(2, 1) = 1;
  const Eigen::Matrix2d reduced = basis.transpose() * h * basis;
  const Eigen::LDLT<Eigen::Matrix2d> solver(reduced);
  if (solver.info() != Eigen::Success || !solver.isPositive() || reduced.determinant() <= 1e-12 * reduced.trace() * reduced.trace()) return std::nullopt;
  const Eigen::Vector2d u = solver.solve(basis.transpose() * g);
  const Eigen::Rotation2Dd turn(u.y());
  const Eigen::Vector2d translation = centroid + u.x() * strong - turn * centroid;
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = Eigen::AngleAxisd(u.y(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  step.translation() = Eigen::Vector3d(translation.x(), translation.y(), 0);
  return step;
}

}  // namespace

PairResult planar_icp(const PointCloud& target, const PointCloud& source, const Eigen::Isometry3d& initial,
                      const PlanarIcpParams& p, const KdTree* target_tree) {
  PairResult result;
  result.target_from_source = initial;
  if (target.empty() || source.empty()) return result;
  std::optional<KdTree> own_tree;
  if (!target_tree) own_tree.emplace(target.points);
  const KdTree& tree = target_tree ? *target_tree : *own_tree;
  const bool curvature = !target.curvature.empty() && !source.curvature.empty();
  const bool normals = target.has_normals();
  const bool normal_test = normals && source.has_normals() && p.max_normal_angle_deg < 180;
  const float min_normal_cos = float(std::cos(p.max_normal_angle_deg * M_PI / 180));
  const std::size_t n = source.size();
  // Per source point: its correspondence (or none) this iteration; written in parallel, read in order.
  std::vector<std::int64_t> match(n, -1);
  std::vector<Eigen::Vector3d> moved(n);
  std::vector<Eigen::Isometry3d> at_final_distance;
  int level = 0, at_level = 0;
  for (int it = 0; it < p.max_iterations; ++it) {
    // Coarse to fine: halve the distance after five iterations, or sooner once the steps
    // are small, down to the overlap radius.
    const double distance = std::max(p.overlap_radius, p.start_distance * std::pow(0.5, level));
    const float distance_sq = float(distance * distance);
    // Far from the final distance every fourth source point is enough to move the scan.
    const std::size_t stride = distance > 2 * p.overlap_radius ? 4 : 1;
    const Eigen::Isometry3d& t = result.target_from_source;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048), [&](const tbb::blocked_range<std::size_t>& range) {
      std::vector<std::uint32_t> index;
      std::vector<float> squared;
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        match[i] = -1;
        if (i % stride != 0 || !source.points[i].allFinite()) continue;
        moved[i] = t * source.points[i].cast<double>();
        if (tree.knn(moved[i].cast<float>(), 1, index, squared) == 0 || squared[0] > distance_sq) continue;
        const auto j = index[0];
        if (std::abs(double(target.points[j].z()) - moved[i].z()) > p.height_band) continue;
        if (curvature && std::abs(target.curvature[j] - source.curvature[i]) > p.curvature_band) continue;
        if (normal_test) {
          const Eigen::Vector3f ns = t.linear().cast<float>() * source.normals[i], nt = target.normals[j];
          if (ns.allFinite() && nt.allFinite() && ns.dot(nt) < min_normal_cos) continue;
        }
        match[i] = j;
      }
    });
    std::vector<Eigen::Vector2d> from, to;
    // Point-to-plane in the plane where the target has normals: each correspondence constrains the
    // motion along its wall's horizontal normal, so scans slide into place along walls instead of
    // crawling point to point. Floor points (vertical normals) constrain nothing in x, y, yaw.
    Eigen::Matrix3d normal_matrix = Eigen::Matrix3d::Zero();
    Eigen::Vector3d normal_rhs = Eigen::Vector3d::Zero();
    std::size_t constrained = 0;
    Eigen::Vector2d constrained_sum = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      if (match[i] < 0) continue;
      const std::size_t j = std::size_t(match[i]);
      const Eigen::Vector3d q = target.points[j].cast<double>();
      from.push_back(moved[i].head<2>());
      to.push_back(q.head<2>());
      if (!normals) continue;
      const Eigen::Vector2d nrm = target.normals[j].head<2>().cast<double>();
      if (!nrm.allFinite() || nrm.norm() < 0.3) continue;
      const Eigen::Vector2d x = moved[i].head<2>();
      const Eigen::Vector3d jacobian(nrm.x(), nrm.y(), nrm.dot(Eigen::Vector2d(-x.y(), x.x())));
      const double residual = nrm.dot(x - q.head<2>());
      normal_matrix += jacobian * jacobian.transpose();
      normal_rhs -= jacobian * residual;
      ++constrained;
      constrained_sum += x;
    }
    result.iterations = it + 1;
    result.correspondences = from.size();
    if (from.size() < p.min_correspondences) break;
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    const Eigen::LDLT<Eigen::Matrix3d> solver(normal_matrix);
    const auto weak = p.yaw_only || constrained < p.min_correspondences ? std::nullopt : weak_direction(normal_matrix, p.min_constraint_ratio);
    const auto holding = weak ? step_holding(normal_matrix, normal_rhs, constrained_sum / double(constrained), *weak) : std::nullopt;
    if (holding) {
      step = *holding;
    } else if (constrained >= p.min_correspondences && solver.info() == Eigen::Success && solver.isPositive() &&
               normal_matrix.determinant() > 1e-9 * std::pow(double(constrained), 3)) {
      Eigen::Vector3d delta = solver.solve(normal_rhs);  // tx, ty, yaw about the target origin
      if (p.yaw_only) delta = Eigen::Vector3d(0, 0, normal_rhs.z() / normal_matrix(2, 2));
      step.linear() = Eigen::AngleAxisd(delta.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      step.translation() = Eigen::Vector3d(delta.x(), delta.y(), 0);
    } else {
      step = fit_planar_motion(from, to);  // no walls in view: point to point
    }
    result.target_from_source = step * result.target_from_source;
    const double moved_by = step.translation().norm(), turned_by = std::abs(Eigen::AngleAxisd(step.linear()).angle());
    if (distance > p.overlap_radius) {
      if (++at_level >= 5 || (moved_by < 10 * p.converged_translation && turned_by < 10 * p.converged_rotation)) ++level, at_level = 0;
      continue;
    }
    // Converged: the step is tiny, or on sampled clouds the correspondences flip back and
    // forth and the estimate circles within a few steps' worth of the thresholds.
    at_final_distance.push_back(result.target_from_source);
    bool settled = moved_by < p.converged_translation && turned_by < p.converged_rotation;
    constexpr std::size_t window = 5;
    if (!settled && at_final_distance.size() > window) {
      const Eigen::Isometry3d net = at_final_distance[at_final_distance.size() - 1 - window].inverse() * result.target_from_source;
      settled = net.translation().norm() < window * p.converged_translation &&
                std::abs(Eigen::AngleAxisd(net.linear()).angle()) < window * p.converged_rotation;
    }
    if (settled) {
      result.converged = true;
      break;
    }
  }
  return result;
}

}  // namespace semap::register_scans
