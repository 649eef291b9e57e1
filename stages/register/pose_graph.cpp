#include "pose_graph.hpp"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <cmath>

#include "semap/common/error.hpp"
#include "semap/common/planar_cost.hpp"

namespace semap::register_scans {

namespace {

// Translation and unit quaternion per pose (Ceres' pose_graph_3d formulation).
struct SpatialEdgeCost {
  Eigen::Vector3d translation;
  Eigen::Quaterniond rotation;
  Eigen::Matrix<double, 6, 1> inverse_sigma;
  template <class T>
  bool operator()(const T* pa, const T* qa, const T* pb, const T* qb, T* out) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_a(pa), p_b(pb);
    const Eigen::Map<const Eigen::Quaternion<T>> q_a(qa), q_b(qb);
    const Eigen::Quaternion<T> q_a_inverse = q_a.conjugate();
    const Eigen::Quaternion<T> q_ab = q_a_inverse * q_b;
    const Eigen::Matrix<T, 3, 1> p_ab = q_a_inverse * (p_b - p_a);
    const Eigen::Quaternion<T> dq = rotation.template cast<T>() * q_ab.conjugate();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> residual(out);
    residual.template head<3>() = p_ab - translation.template cast<T>();
    residual.template tail<3>() = T(2.0) * dq.vec();
    residual = residual.cwiseProduct(inverse_sigma.template cast<T>());
    return true;
  }
};

double yaw_of(const Eigen::Isometry3d& pose) { return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0)); }

}  // namespace

PoseGraphReport optimise_pose_graph(std::vector<Eigen::Isometry3d>& poses, const std::vector<PoseGraphEdge>& edges,
                                    std::size_t anchor, bool planar) {
  PoseGraphReport report;
  if (poses.empty()) return report;
  if (anchor >= poses.size()) throw InternalError("pose graph anchor out of range");
  for (const auto& e : edges)
    if (e.from >= poses.size() || e.to >= poses.size() || e.from == e.to) throw InternalError("pose graph edge out of range");
  ceres::Problem problem;
  std::vector<std::array<double, 3>> planar_state(poses.size());
  std::vector<Eigen::Vector3d> translation(poses.size());
  std::vector<Eigen::Quaterniond> rotation(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    planar_state[i] = {poses[i].translation().x(), poses[i].translation().y(), yaw_of(poses[i])};
    translation[i] = poses[i].translation();
    rotation[i] = Eigen::Quaterniond(poses[i].linear()).normalized();
  }
  for (const auto& e : edges) {
    ceres::LossFunction* loss = e.robust ? new ceres::CauchyLoss(2.0) : nullptr;
    if (planar) {
      auto* cost = new ceres::AutoDiffCostFunction<PlanarMotionCost, 3, 3, 3>(
          new PlanarMotionCost{e.from_T_to.translation().x(), e.from_T_to.translation().y(), yaw_of(e.from_T_to), e.sigma_xy, e.sigma_yaw});
      problem.AddResidualBlock(cost, loss, planar_state[e.from].data(), planar_state[e.to].data());
    } else {
      Eigen::Matrix<double, 6, 1> inverse_sigma;
      inverse_sigma << 1 / e.sigma_xy, 1 / e.sigma_xy, 1 / e.sigma_z, 1 / e.sigma_tilt, 1 / e.sigma_tilt, 1 / e.sigma_yaw;
      auto* cost = new ceres::AutoDiffCostFunction<SpatialEdgeCost, 6, 3, 4, 3, 4>(
          new SpatialEdgeCost{e.from_T_to.translation(), Eigen::Quaterniond(e.from_T_to.linear()).normalized(), inverse_sigma});
      problem.AddResidualBlock(cost, loss, translation[e.from].data(), rotation[e.from].coeffs().data(), translation[e.to].data(),
                               rotation[e.to].coeffs().data());
    }
  }
  if (problem.NumResidualBlocks() == 0) {
    report.solved = true;
    report.message = "no edges";
    return report;
  }
  if (planar) {
    if (problem.HasParameterBlock(planar_state[anchor].data())) problem.SetParameterBlockConstant(planar_state[anchor].data());
  } else {
    for (std::size_t i = 0; i < poses.size(); ++i)
      if (problem.HasParameterBlock(rotation[i].coeffs().data()))
        problem.SetManifold(rotation[i].coeffs().data(), new ceres::EigenQuaternionManifold);
    if (problem.HasParameterBlock(translation[anchor].data())) {
      problem.SetParameterBlockConstant(translation[anchor].data());
      problem.SetParameterBlockConstant(rotation[anchor].coeffs().data());
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = poses.size() <= 300 ? ceres::DENSE_QR : ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = 200;
  options.num_threads = 1;  // a small problem; one thread keeps the sums, and so the bytes, fixed
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  report.solved = summary.IsSolutionUsable();
  report.iterations = int(summary.iterations.size());
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.message = summary.BriefReport();
  if (!report.solved) return report;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (planar) {
      const double z = poses[i].translation().z();
      poses[i].linear() = Eigen::AngleAxisd(planar_state[i][2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
      poses[i].translation() = Eigen::Vector3d(planar_state[i][0], planar_state[i][1], z);
    } else {
      poses[i].linear() = rotation[i].normalized().toRotationMatrix();
      poses[i].translation() = translation[i];
    }
  }
  return report;
}

}  // namespace semap::register_scans
