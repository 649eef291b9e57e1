// The pose graph of registration's global step: consistent edges bring perturbed poses back to
// the truth; one wrong pairwise edge among good ones is outvoted by the robust loss.
#include <gtest/gtest.h>

#include <cmath>

#include "pose_graph.hpp"
#include "semap/common/random.hpp"
#include "semap/common/raw_scan.hpp"

namespace semap::register_scans {
namespace {

struct Graph {
  std::vector<Eigen::Isometry3d> truth, start;
  std::vector<PoseGraphEdge> edges;
};

// A ring of poses; every pose linked to the next two, and the ring closed.
Graph ring(std::size_t n) {
  Graph g;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 2 * M_PI * double(i) / double(n);
    g.truth.push_back(planar_isometry(3 * std::cos(a), 2 * std::sin(a), a + 0.3 * std::sin(3 * a)));
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t step : {1u, 2u}) {
      PoseGraphEdge e;
      e.from = i;
      e.to = (i + step) % n;
      e.from_T_to = g.truth[e.from].inverse() * g.truth[e.to];
      e.robust = true;
      g.edges.push_back(e);
    }
  Rng rng(5);
  g.start = g.truth;
  for (std::size_t i = 1; i < n; ++i) g.start[i] = g.truth[i] * planar_isometry(rng.normal(0, 0.2), rng.normal(0, 0.2), rng.normal(0, 0.08));
  return g;
}

double worst_error_cm(const std::vector<Eigen::Isometry3d>& a, const std::vector<Eigen::Isometry3d>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i].inverse() * b[i]).translation().norm() * 100);
  return worst;
}

TEST(PoseGraph, PlanarConsistentEdgesRecoverTheTruth) {
  Graph g = ring(12);
  std::vector<Eigen::Isometry3d> poses = g.start;
  EXPECT_GT(worst_error_cm(poses, g.truth), 10);
  const PoseGraphReport report = optimise_pose_graph(poses, g.edges, 0, true);
  ASSERT_TRUE(report.solved) << report.message;
  EXPECT_LT(worst_error_cm(poses, g.truth), 1e-3);
  EXPECT_LT(report.final_cost, 1e-9);
}

TEST(PoseGraph, SpatialConsistentEdgesRecoverTheTruth) {
  Graph g = ring(12);
  // Tilt and lift the truth a little so all six degrees of freedom are exercised.
  for (std::size_t i = 0; i < g.truth.size(); ++i) {
    g.truth[i].translation().z() = 0.02 * double(i % 3);
    g.truth[i].linear() = g.truth[i].linear() * Eigen::AngleAxisd(0.01 * double(i % 4), Eigen::Vector3d::UnitX()).toRotationMatrix();
  }
  for (auto& e : g.edges) e.from_T_to = g.truth[e.from].inverse() * g.truth[e.to];
  g.start[0] = g.truth[0];
  std::vector<Eigen::Isometry3d> poses = g.start;
  const PoseGraphReport report = optimise_pose_graph(poses, g.edges, 0, false);
  ASSERT_TRUE(report.solved) << report.message;
  EXPECT_LT(worst_error_cm(poses, g.truth), 1e-3);
}

TEST(PoseGraph, OneWrongEdgeIsOutvoted) {
  Graph g = ring(12);
  g.edges[5].from_T_to = g.edges[5].from_T_to * planar_isometry(0.5, -0.3, 0.2);  // a pair that converged to the wrong place
  std::vector<Eigen::Isometry3d> poses = g.start;
  optimise_pose_graph(poses, g.edges, 0, true);
  for (auto& e : g.edges) e.robust = false;
  std::vector<Eigen::Isometry3d> least_squares = g.start;
  optimise_pose_graph(least_squares, g.edges, 0, true);
  EXPECT_LT(worst_error_cm(poses, g.truth), 0.5);          // measured: 0.05 cm
  EXPECT_GT(worst_error_cm(least_squares, g.truth), 10.0);  // measured: 27 cm
}

TEST(PoseGraph, TheAnchorStaysWhereItIs) {
  Graph g = ring(6);
  std::vector<Eigen::Isometry3d> poses = g.start;
  poses[2] = g.truth[2];
  const Eigen::Isometry3d before = poses[2];
  optimise_pose_graph(poses, g.edges, 2, true);
  EXPECT_TRUE(poses[2].isApprox(before, 1e-12));
}

}  // namespace
}  // namespace semap::register_scans
