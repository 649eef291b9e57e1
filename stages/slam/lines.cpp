#include "lines.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "semap/common/random.hpp"

namespace semap::slam {

Eigen::Vector2d LineFeature::normal() const { return {std::cos(angle), std::sin(angle)}; }

std::vector<Eigen::Vector2d> scan_points(const float* ranges, std::size_t beams, double angle_min, double angle_increment,
                                         double range_max, const Eigen::Vector2d& laser_in_base) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(beams);
  for (std::size_t b = 0; b < beams; ++b) {
    const double r = ranges[b];
    if (!std::isfinite(r) || r <= 0 || r >= range_max) continue;
    const double a = angle_min + double(b) * angle_increment;
    points.push_back(laser_in_base + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return points;
}

LineFeature fit_line(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= double(points.size());
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const auto& p : points) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(covariance);
  const Eigen::Vector2d direction = solver.eigenvectors().col(1);
  Eigen::Vector2d normal(-direction.y(), direction.x());
  double distance = normal.dot(mean);
  if (distance < 0) normal = -normal, distance = -distance;
  double lo = 0, hi = 0, squares = 0;
  for (const auto& p : points) {
    const double t = direction.dot(p - mean);
    lo = std::min(lo, t), hi = std::max(hi, t);
    squares += std::pow(normal.dot(p) - distance, 2);
  }
  LineFeature line;
  line.angle = std::atan2(normal.y(), normal.x());
  line.distance = distance;
  line.start = mean + lo * direction;
  line.end = mean + hi * direction;
  line.points = int(points.size());
  line.rms = std::sqrt(squares / double(points.size()));
  return line;
}

std::vector<LineFeature> extract_lines(const std::vector<Eigen::Vector2d>& points, const LineParams& params, std::uint64_t seed) {
  std::vector<LineFeature> lines;
  std::vector<std::size_t> remaining(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) remaining[i] = i;
  Rng rng(seed);
  int fruitless = 0;  // lines in a row whose inliers formed no run long enough
  const std::size_t min_points = std::size_t(std::max(params.min_points, 2));
  while (int(lines.size()) < params.max_lines && remaining.size() >= min_points && fruitless < 3) {
    const std::size_t n = remaining.size();
    std::size_t best_count = 0;
    Eigen::Vector2d best_normal = Eigen::Vector2d::UnitX();
    double best_offset = 0;
    long needed = params.iterations;
    for (long it = 0; it < needed; ++it) {
      // Pairs of nearby beams: both on one wall far more often than two points drawn anywhere.
      const std::size_t a = std::size_t(rng.below(n));
      const std::size_t step = 1 + std::size_t(rng.below(std::uint64_t(std::max<std::size_t>(1, std::min<std::size_t>(std::size_t(params.pair_window), n - 1)))));
      const std::size_t b = a + step < n ? a + step : (a >= step ? a - step : (a + 1) % n);
      const Eigen::Vector2d d = points[remaining[b]] - points[remaining[a]];
      if (d.norm() < 1e-3) continue;
      const Eigen::Vector2d normal = Eigen::Vector2d(-d.y(), d.x()).normalized();
      const double offset = normal.dot(points[remaining[a]]);
      std::size_t count = 0;
      for (const auto i : remaining) count += std::abs(normal.dot(points[i]) - offset) < params.distance;
      if (count > best_count) {
        best_count = count, best_normal = normal, best_offset = offset;
        const double share = double(count) / double(n);
        if (share > 0.999) break;
        needed = std::min<long>(params.iterations, long(std::ceil(std::log(0.01) / std::log(1 - share * share))) + 1);
      }
    }
    if (best_count < min_points) break;
    auto inliers_of = [&](const Eigen::Vector2d& normal, double offset) {
      std::vector<std::size_t> in;
      for (const auto i : remaining)
        if (std::abs(normal.dot(points[i]) - offset) < params.distance) in.push_back(i);
      return in;
    };
    std::vector<std::size_t> inliers = inliers_of(best_normal, best_offset);
    std::vector<Eigen::Vector2d> inlier_points;
    for (const auto i : inliers) inlier_points.push_back(points[i]);
    const LineFeature refit = fit_line(inlier_points);
    const auto refit_inliers = inliers_of(refit.normal(), refit.distance);
    if (refit_inliers.size() >= min_points) inliers = refit_inliers;
    // Collinear inliers of different walls (a counter front and the wall beyond it): runs.
    const Eigen::Vector2d direction(-refit.normal().y(), refit.normal().x());
    std::vector<std::pair<double, std::size_t>> along;
    for (const auto i : inliers) along.emplace_back(direction.dot(points[i]), i);
    std::sort(along.begin(), along.end());
    bool kept = false;
    for (std::size_t first = 0; first < along.size();) {
      std::size_t last = first;
      while (last + 1 < along.size() && along[last + 1].first - along[last].first <= params.max_gap) ++last;
      if (last - first + 1 >= min_points && along[last].first - along[first].first >= params.min_length) {
        std::vector<Eigen::Vector2d> run;
        for (std::size_t k = first; k <= last; ++k) run.push_back(points[along[k].second]);
        lines.push_back(fit_line(run));
        kept = true;
      }
      first = last + 1;
    }
    fruitless = kept ? 0 : fruitless + 1;
    std::vector<bool> taken(points.size(), false);
    for (const auto i : inliers) taken[i] = true;
    remaining.erase(std::remove_if(remaining.begin(), remaining.end(), [&](std::size_t i) { return taken[i]; }), remaining.end());
  }
  return lines;
}

}  // namespace semap::slam
