// The picture of one interaction: left, the gripper trajectory in its own plane with the
// fitted line (blue) and circle (red), the chosen one drawn thick; right, the points that
// appeared, seen along the opening direction (grey), the front's face on its plane (green) and
// the outline measured from it.
#include "picture.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "semap/common/geometry.hpp"

namespace semap::interact {
namespace {

constexpr int kPanel = 400, kMargin = 20;

// Maps 2D points into a panel at `left`, keeping the aspect.
struct Fit2d {
  Eigen::Vector2d low, scale_origin;
  double scale = 1;
  int left = 0;
  Fit2d(const std::vector<Eigen::Vector2d>& q, int left_px) : left(left_px) {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = Eigen::Vector2d::Constant(-1e9);
    for (const auto& p : q) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    if (q.empty()) lo = hi = Eigen::Vector2d::Zero();
    const double span = std::max({(hi - lo).maxCoeff(), 0.05});
    scale = (kPanel - 2 * kMargin) / span;
    low = (lo + hi) / 2 - Eigen::Vector2d::Constant(span / 2);
  }
  Eigen::Vector2d operator()(const Eigen::Vector2d& p) const {
    return {left + kMargin + (p.x() - low.x()) * scale, kPanel - kMargin - (p.y() - low.y()) * scale};
  }
};

}  // namespace

Image interaction_picture(const std::vector<Eigen::Vector3d>& trajectory, const Articulation& joint, const FrontMeasure& front) {
  Image image = blank_image(2 * kPanel, kPanel);
  draw_line(image, kPanel, 0, kPanel, kPanel, 0xC0C0C0u, 1);
  if (!trajectory.empty()) {
    // The trajectory's own plane: its two principal directions.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : trajectory) centroid += p;
    centroid /= double(trajectory.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const auto& p : trajectory) covariance += (p - centroid) * (p - centroid).transpose();
    const Eigen::Matrix3d axes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvectors();
    auto flat = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d(axes.col(2).dot(p - centroid), axes.col(1).dot(p - centroid)); };
    std::vector<Eigen::Vector2d> q;
    for (const auto& p : trajectory)
      if (p.allFinite()) q.push_back(flat(p));
    const Fit2d map(q, 0);
    if (joint.prismatic.valid) {
      const Eigen::Vector2d a = map(flat(joint.prismatic.origin - 0.05 * joint.prismatic.axis));
      const Eigen::Vector2d b = map(flat(joint.prismatic.origin + (joint.prismatic.range + 0.05) * joint.prismatic.axis));
      draw_line(image, a.x(), a.y(), b.x(), b.y(), 0x2060FFu, joint.type == JointType::Prismatic ? 3 : 1);
    }
    if (joint.revolute.valid) {
      const Eigen::Vector3d n = joint.revolute.axis.normalized();
      const Eigen::Vector3d e1 = (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized(), e2 = n.cross(e1);
      Eigen::Vector2d previous;
      for (int k = 0; k <= 72; ++k) {
        const double a = 2 * M_PI * k / 72;
        const Eigen::Vector2d p = map(flat(joint.revolute.origin + joint.revolute.radius * (std::cos(a) * e1 + std::sin(a) * e2)));
        if (k) draw_line(image, previous.x(), previous.y(), p.x(), p.y(), 0xE02020u, joint.type == JointType::Revolute ? 3 : 1);
        previous = p;
      }
    }
    for (const auto& p : q) {
      const Eigen::Vector2d px = map(p);
      draw_dot(image, px.x(), px.y(), 3, 0x000000u);
    }
  }
  if (front.valid) {
    auto flat = [&](const Eigen::Vector3f& p) { return Eigen::Vector2d(front.across.dot(p.cast<double>()), front.upright.dot(p.cast<double>())); };
    std::vector<Eigen::Vector2d> all, face;
    for (const auto& p : front.difference) all.push_back(flat(p));
    for (const auto& p : front.face) face.push_back(flat(p));
    std::vector<Eigen::Vector2d> outline;
    for (const auto& c : front.outline) outline.emplace_back(front.across.dot(c), front.upright.dot(c));
    std::vector<Eigen::Vector2d> extent = all;
    extent.insert(extent.end(), outline.begin(), outline.end());
    const Fit2d map(extent, kPanel);
    for (const auto& p : all) {
      const Eigen::Vector2d px = map(p);
      draw_dot(image, px.x(), px.y(), 2, 0xA0A0A0u);
    }
    // The face as measured (on its plane), and the outline it gave.
    for (const auto& p : face) {
      const Eigen::Vector2d px = map(p);
      draw_dot(image, px.x(), px.y(), 3, 0x00A000u);
    }
    for (std::size_t k = 0; k < outline.size(); ++k) {
      const Eigen::Vector2d a = map(outline[k]), b = map(outline[(k + 1) % outline.size()]);
      draw_line(image, a.x(), a.y(), b.x(), b.y(), 0x00A000u, 2);
    }
  }
  return image;
}

}  // namespace semap::interact
