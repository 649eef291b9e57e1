#include "articulation.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "semap/common/random.hpp"

namespace semap::interact {
namespace {

// Sturm et al. 2011: parameters of each model for the BIC.
constexpr double kRigidParams = 6, kPrismaticParams = 8, kRevoluteParams = 9;

// The robust negative log-likelihood: squared residuals in sigmas, outliers capped (a slip
// costs the same whatever model it ruins).
double robust_cost(const std::vector<double>& residuals, const Params& p) {
  double cost = 0;
  for (double r : residuals) cost += std::min(r * r / (p.sigma * p.sigma), p.outlier_sigmas * p.outlier_sigmas);
  return cost;
}

// RANSAC's stopping rule: samples needed to draw one all-inlier sample with 99.9 % confidence
// at the inlier share seen so far.
int adaptive_iterations(double inlier_share, int sample_size) {
  const double all_inliers = std::pow(std::clamp(inlier_share, 1e-6, 1.0), sample_size);
  if (all_inliers >= 1.0 - 1e-12) return 1;
  return int(std::ceil(std::log(1e-3) / std::log(1.0 - all_inliers)));
}

double bic(const std::vector<double>& residuals, double parameters, const Params& p) {
  return robust_cost(residuals, p) + parameters * std::log(double(residuals.size()));
}

std::vector<std::size_t> inliers_of(const std::vector<double>& residuals, const Params& p) {
  std::vector<std::size_t> in;
  for (std::size_t i = 0; i < residuals.size(); ++i)
    if (residuals[i] <= p.outlier_sigmas * p.sigma) in.push_back(i);
  return in;
}

double rms_of(const std::vector<double>& residuals, const std::vector<std::size_t>& in) {
  double sum = 0;
  for (auto i : in) sum += residuals[i] * residuals[i];
  return in.empty() ? 0 : std::sqrt(sum / double(in.size()));
}

// Principal axes of a point subset: centroid and eigenvectors (ascending eigenvalues).
void principal_axes(const std::vector<Eigen::Vector3d>& x, const std::vector<std::size_t>& in, Eigen::Vector3d& centroid, Eigen::Matrix3d& axes) {
  centroid.setZero();
  for (auto i : in) centroid += x[i];
  centroid /= double(in.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (auto i : in) covariance += (x[i] - centroid) * (x[i] - centroid).transpose();
  axes = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvectors();
}

std::vector<double> line_residuals(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& point, const Eigen::Vector3d& direction) {
  std::vector<double> r;
  for (const auto& p : x) r.push_back((p - point - (p - point).dot(direction) * direction).norm());
  return r;
}

// RANSAC's samples: first the spread ones a path offers without chance (pairs half the path
// apart, triples a third apart, each start in turn), then random ones. A trajectory has a few
// hundred positions, so the spread samples come first and decide: the type does not change
// with the seed (a random draw that could flip the winner made one real run's type seed-dependent).
std::pair<Eigen::Vector3d, Eigen::Vector3d> sample_pair(const std::vector<Eigen::Vector3d>& x, int it, Rng& rng) {
  const std::size_t n = x.size(), i = std::size_t(it);
  if (i < n / 2) return {x[i], x[i + n / 2]};
  return {x[rng.below(n)], x[rng.below(n)]};
}
std::array<Eigen::Vector3d, 3> sample_triple(const std::vector<Eigen::Vector3d>& x, int it, Rng& rng) {
  const std::size_t n = x.size(), i = std::size_t(it);
  if (i < n / 3) return {x[i], x[i + n / 3], x[i + 2 * (n / 3)]};
  return {x[rng.below(n)], x[rng.below(n)], x[rng.below(n)]};
}

ModelFit fit_prismatic(const std::vector<Eigen::Vector3d>& x, const Params& p, Rng& rng) {
  ModelFit fit;
  const double threshold = p.outlier_sigmas * p.sigma;
  std::size_t best_count = 0;
  Eigen::Vector3d best_a, best_direction;
  for (int it = 0, needed = p.iterations; it < std::min(p.iterations, needed); ++it) {
    const auto& [a, b] = sample_pair(x, it, rng);
    if ((b - a).norm() < p.min_motion / 2) continue;
    const Eigen::Vector3d direction = (b - a).normalized();
    std::size_t count = 0;
    for (const auto& q : x) count += (q - a - (q - a).dot(direction) * direction).squaredNorm() <= threshold * threshold;
    if (count > best_count) {
      best_count = count, best_a = a, best_direction = direction;
      needed = adaptive_iterations(double(count) / double(x.size()), 2);
    }
  }
  if (best_count < 3) return fit;
  std::vector<std::size_t> best = inliers_of(line_residuals(x, best_a, best_direction), p);
  if (best.size() < 3) return fit;
  Eigen::Vector3d centroid, direction;
  Eigen::Matrix3d axes;
  for (int refine = 0; refine < 3; ++refine) {
    principal_axes(x, best, centroid, axes);
    direction = axes.col(2);
    best = inliers_of(line_residuals(x, centroid, direction), p);
    if (best.size() < 3) return fit;
  }
  const auto residuals = line_residuals(x, centroid, direction);
  // Opening direction: from the first inlier to the last.
  if ((x[best.back()] - x[best.front()]).dot(direction) < 0) direction = -direction;
  fit.valid = true;
  fit.axis = direction;
  fit.origin = centroid + (x[best.front()] - centroid).dot(direction) * direction;
  fit.range = (x[best.back()] - x[best.front()]).dot(direction);
  fit.inliers = best.size();
  fit.rms = rms_of(residuals, best);
  fit.bic = bic(residuals, kPrismaticParams, p);
  return fit;
}

struct Circle {
  Eigen::Vector3d centre, normal;
  double radius = 0;
};

std::vector<double> circle_residuals(const std::vector<Eigen::Vector3d>& x, const Circle& c) {
  std::vector<double> r;
  for (const auto& p : x) {
    const double off_plane = c.normal.dot(p - c.centre);
    const double in_plane = (p - c.centre - off_plane * c.normal).norm() - c.radius;
    r.push_back(std::sqrt(off_plane * off_plane + in_plane * in_plane));
  }
  return r;
}

bool circle_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, Circle& out) {
  const Eigen::Vector3d ab = b - a, ac = c - a, n = ab.cross(ac);
  if (n.squaredNorm() < 1e-12) return false;
  out.centre = a + (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2 * n.squaredNorm());
  out.normal = n.normalized();
  out.radius = (a - out.centre).norm();
  return true;
}

// Least squares circle of the inliers: their plane, then the algebraic fit in it refined by
// Gauss-Newton on the geometric distances.
bool refine_circle(const std::vector<Eigen::Vector3d>& x, const std::vector<std::size_t>& in, Circle& c) {
  Eigen::Vector3d centroid;
  Eigen::Matrix3d axes;
  principal_axes(x, in, centroid, axes);
  const Eigen::Vector3d u = axes.col(2), v = axes.col(1), n = axes.col(0);
  std::vector<Eigen::Vector2d> q;
  for (auto i : in) q.emplace_back(u.dot(x[i] - centroid), v.dot(x[i] - centroid));
  Eigen::MatrixXd A(q.size(), 3);
  Eigen::VectorXd rhs(q.size());
  for (std::size_t k = 0; k < q.size(); ++k) A.row(Eigen::Index(k)) << q[k].x(), q[k].y(), 1.0, rhs[Eigen::Index(k)] = -q[k].squaredNorm();
  const Eigen::Vector3d kasa = A.colPivHouseholderQr().solve(rhs);
  Eigen::Vector2d centre(-kasa[0] / 2, -kasa[1] / 2);
  double radius2 = centre.squaredNorm() - kasa[2];
  if (!(radius2 > 0)) return false;
  double radius = std::sqrt(radius2);
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (const auto& p : q) {
      const Eigen::Vector2d d = p - centre;
      const double dist = d.norm();
      if (dist < 1e-9) continue;
      const Eigen::Vector3d J(-d.x() / dist, -d.y() / dist, -1.0);
      JtJ += J * J.transpose();
      Jtr += J * (dist - radius);
    }
    const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) break;
    centre += step.head<2>();
    radius += step[2];
    if (step.norm() < 1e-9) break;
  }
  c.centre = centroid + centre.x() * u + centre.y() * v;
  c.normal = n;
  c.radius = std::abs(radius);
  return std::isfinite(c.radius);
}

ModelFit fit_revolute(const std::vector<Eigen::Vector3d>& x, const Params& p, Rng& rng) {
  ModelFit fit;
  const double threshold = p.outlier_sigmas * p.sigma;
  std::size_t best_count = 0;
  Circle circle;
  for (int it = 0, needed = p.iterations; it < std::min(p.iterations, needed); ++it) {
    Circle c;
    const auto& [a, b, d] = sample_triple(x, it, rng);
    if ((a - b).norm() < p.min_motion / 4 || (a - d).norm() < p.min_motion / 4 || (b - d).norm() < p.min_motion / 4) continue;
    if (!circle_through(a, b, d, c) || c.radius > p.max_radius) continue;
    std::size_t count = 0;
    for (const auto& q : x) {
      const double off_plane = c.normal.dot(q - c.centre);
      const double in_plane = (q - c.centre - off_plane * c.normal).norm() - c.radius;
      count += off_plane * off_plane + in_plane * in_plane <= threshold * threshold;
    }
    if (count > best_count) {
      best_count = count, circle = c;
      needed = adaptive_iterations(double(count) / double(x.size()), 3);
    }
  }
  if (best_count < 4) return fit;
  std::vector<std::size_t> best = inliers_of(circle_residuals(x, circle), p);
  if (best.size() < 4) return fit;
  for (int refine = 0; refine < 3; ++refine) {
    if (!refine_circle(x, best, circle) || circle.radius > p.max_radius) return fit;
    best = inliers_of(circle_residuals(x, circle), p);
    if (best.size() < 4) return fit;
  }
  const auto residuals = circle_residuals(x, circle);
  // The angle travelled, unwrapped along the trajectory; the axis turns the motion positive.
  const Eigen::Vector3d u = (x[best.front()] - circle.centre - circle.normal.dot(x[best.front()] - circle.centre) * circle.normal).normalized();
  const Eigen::Vector3d v = circle.normal.cross(u);
  double angle = 0, previous = 0;
  for (auto i : best) {
    const Eigen::Vector3d d = x[i] - circle.centre;
    const double a = std::atan2(v.dot(d), u.dot(d));
    double step = a - previous;
    while (step > M_PI) step -= 2 * M_PI;
    while (step < -M_PI) step += 2 * M_PI;
    angle += step;
    previous = a;
  }
  fit.valid = true;
  fit.axis = angle >= 0 ? circle.normal : Eigen::Vector3d(-circle.normal);
  fit.range = std::abs(angle);
  fit.origin = circle.centre;
  fit.radius = circle.radius;
  fit.inliers = best.size();
  fit.rms = rms_of(residuals, best);
  fit.bic = bic(residuals, kRevoluteParams, p);
  return fit;
}

ModelFit fit_rigid(const std::vector<Eigen::Vector3d>& x, const Params& p) {
  // The robust centre: the coordinate-wise median.
  ModelFit fit;
  Eigen::Vector3d centre;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> values;
    for (const auto& q : x) values.push_back(q[k]);
    std::nth_element(values.begin(), values.begin() + long(values.size() / 2), values.end());
    centre[k] = values[values.size() / 2];
  }
  std::vector<double> residuals;
  for (const auto& q : x) residuals.push_back((q - centre).norm());
  const auto in = inliers_of(residuals, p);
  fit.valid = true;
  fit.origin = centre;
  fit.inliers = in.size();
  fit.rms = rms_of(residuals, in);
  fit.bic = bic(residuals, kRigidParams, p);
  return fit;
}

// The positions at least `spacing` apart along the path (each kept one that far from the last
// kept): a gripper that pauses mid-motion, or a log recorded faster, does not weigh its models by
// where it waited. One real door run rests for most of its samples halfway.
std::vector<Eigen::Vector3d> spaced_along_path(const std::vector<Eigen::Vector3d>& positions, double spacing) {
  std::vector<Eigen::Vector3d> kept = {positions.front()};
  for (std::size_t i = 1; i < positions.size(); ++i)
    if ((positions[i] - kept.back()).norm() >= spacing) kept.push_back(positions[i]);
  if (kept.size() < 3) return positions;
  return kept;
}

}  // namespace

std::string to_string(JointType type) {
  switch (type) {
    case JointType::Rigid: return "rigid";
    case JointType::Prismatic: return "prismatic";
    case JointType::Revolute: return "revolute";
    default: return "not_articulated";
  }
}

Articulation fit_articulation(const std::vector<Eigen::Vector3d>& positions, const Params& params, std::uint64_t seed) {
  Articulation out;
  if (positions.size() < 3) {
    out.why = std::to_string(positions.size()) + " positions: too few to tell a joint (did the grasp slip at once?)";
    return out;
  }
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (!positions[i].allFinite()) {
      out.why = "position " + std::to_string(i) + " is not finite";
      return out;
    }
  double moved = 0;
  for (const auto& p : positions) moved = std::max(moved, (p - positions.front()).norm());
  if (moved < params.min_motion) {
    out.why = "the gripper moved " + std::to_string(moved * 100).substr(0, 4) + " cm at most: nothing opened";
    return out;
  }
  if (moved < params.min_decisive_motion) {
    out.why = "the gripper moved " + std::to_string(moved * 100).substr(0, 4) + " cm: too little to tell a door's arc from a drawer's line";
    return out;
  }
  // The random samples after the spread ones come from a stream fixed by the trajectory, not by
  // `seed`: a joint's type is the data's, never the draw's.
  (void)seed;
  // The type from the positions spaced along the path (a pause does not vote); the chosen
  // model's parameters from every position, whose many samples average the noise (the real
  // doors' radii and axes spread as much as before spacing), unless that fit fails.
  const std::vector<Eigen::Vector3d> path = spaced_along_path(positions, params.sigma / 2);
  Rng rng(0x5eed0000u + path.size());
  out.rigid = fit_rigid(path, params);
  out.prismatic = fit_prismatic(path, params, rng);
  out.revolute = fit_revolute(path, params, rng);
  out.type = JointType::Rigid;
  double best = out.rigid.bic;
  if (out.prismatic.valid && out.prismatic.bic < best) best = out.prismatic.bic, out.type = JointType::Prismatic;
  if (out.revolute.valid && out.revolute.bic < best) out.type = JointType::Revolute;
  if (path.size() == positions.size() || out.type == JointType::Rigid) return out;
  Rng all_rng(0x5eed0000u + positions.size());
  const bool prismatic = out.type == JointType::Prismatic;
  ModelFit& chosen = prismatic ? out.prismatic : out.revolute;
  ModelFit all = prismatic ? fit_prismatic(positions, params, all_rng) : fit_revolute(positions, params, all_rng);
  all.bic = chosen.bic;  // the BICs compared stay those of the spaced path
  if (all.valid && all.axis.dot(chosen.axis) > std::cos(5 * M_PI / 180)) chosen = all;
  return out;
}

}  // namespace semap::interact
