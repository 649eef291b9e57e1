// Feature SLAM (Trevor et al. III): wall lines from a 2D laser scan, and the factor graph over a
// drive through a room with an island, against odometry that drifts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lines.hpp"
#include "semap/common/random.hpp"
#include "slam.hpp"

namespace semap::slam {
namespace {

struct Wall {
  Eigen::Vector2d a, b;
};

// A 6 x 4 m room with a door gap in its south wall and a 1.6 x 0.8 m island (seen from all sides).
std::vector<Wall> room() {
  return {{{0, 0}, {2.5, 0}}, {{3.5, 0}, {6, 0}}, {{6, 0}, {6, 4}}, {{6, 4}, {0, 4}}, {{0, 4}, {0, 0}},
          {{2.2, 1.6}, {3.8, 1.6}}, {{3.8, 1.6}, {3.8, 2.4}}, {{3.8, 2.4}, {2.2, 2.4}}, {{2.2, 2.4}, {2.2, 1.6}}};
}

constexpr int kBeams = 541;
constexpr double kAngleMin = -135 * M_PI / 180, kIncrement = 270 * M_PI / 180 / (kBeams - 1), kRangeMax = 30;

// Ranges of a laser at the base's origin, the nearest wall per beam, with 1 cm noise.
std::vector<float> cast(const std::vector<Wall>& walls, const Pose2d& pose, Rng& rng) {
  std::vector<float> ranges(kBeams, NAN);
  const Eigen::Vector2d origin(pose.x, pose.y);
  for (int b = 0; b < kBeams; ++b) {
    const double angle = pose.yaw + kAngleMin + b * kIncrement;
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    double best = kRangeMax;
    for (const auto& w : walls) {
      const Eigen::Vector2d e = w.b - w.a;
      const double denominator = d.x() * (-e.y()) - d.y() * (-e.x());
      if (std::abs(denominator) < 1e-12) continue;
      const Eigen::Vector2d r = w.a - origin;
      const double t = (r.x() * (-e.y()) - r.y() * (-e.x())) / denominator, s = (d.x() * r.y() - d.y() * r.x()) / denominator;
      if (t > 0.05 && s >= 0 && s <= 1) best = std::min(best, t);
    }
    if (best < kRangeMax) ranges[std::size_t(b)] = float(best + rng.normal(0, 0.01));
  }
  return ranges;
}

TEST(SlamLines, ARoomsWallsAreItsLinesAndADoorGapSplitsOne) {
  Rng rng(3);
  const Pose2d pose{3.0, 0.8, -M_PI / 2};  // between the island and the south wall, facing it
  const auto ranges = cast(room(), pose, rng);
  // The scan in the base frame: the laser at the origin.
  const auto points = scan_points(ranges.data(), ranges.size(), kAngleMin, kIncrement, kRangeMax, Eigen::Vector2d::Zero());
  const auto lines = extract_lines(points, LineParams{}, 7);
  // Every line's segment lies on one wall of the room, its ends within 3 cm of it.
  auto to_map = [&](const Eigen::Vector2d& p) { return slam::to_map(pose, p); };
  auto off_wall = [](const Wall& w, const Eigen::Vector2d& p) {
    const double t = std::clamp((p - w.a).dot(w.b - w.a) / (w.b - w.a).squaredNorm(), 0.0, 1.0);
    return (w.a + t * (w.b - w.a) - p).norm();
  };
  std::vector<int> walls_found(room().size(), 0);
  for (const auto& line : lines) {
    bool on_a_wall = false;
    for (std::size_t w = 0; w < room().size(); ++w)
      if (off_wall(room()[w], to_map(line.start)) < 0.03 && off_wall(room()[w], to_map(line.end)) < 0.03) on_a_wall = true, ++walls_found[w];
    EXPECT_TRUE(on_a_wall) << "from " << to_map(line.start).transpose() << " to " << to_map(line.end).transpose();
    EXPECT_LT(line.rms, 0.015);
  }
  // The two halves of the south wall (a door between them) are two lines; east and west one each.
  EXPECT_EQ(walls_found[0], 1);
  EXPECT_EQ(walls_found[1], 1);
  EXPECT_EQ(walls_found[2], 1);
  EXPECT_EQ(walls_found[4], 1);
  EXPECT_GE(lines.size(), 4u);
}

TEST(SlamLines, ScatteredPointsAreNoLine) {
  Rng rng(5);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 400; ++i) points.emplace_back(rng.uniform(-3, 3), rng.uniform(-3, 3));
  EXPECT_TRUE(extract_lines(points, LineParams{}, 1).empty());
}

// A drive round the island twice, odometry drifting as a PR2's wheels do: SLAM keeps the
// trajectory on the walls, a fraction of odometry's error, and sees each wall as one landmark.
TEST(Slam, ADriveRoundTheIslandStaysOnTheWallsWhereOdometryDrifts) {
  Rng rng(11);
  std::vector<Pose2d> truth, odometry;
  Pose2d t{1.2, 1.0, 0}, o = t;
  truth.push_back(t), odometry.push_back(o);
  const std::vector<Eigen::Vector2d> corners{{4.8, 1.0}, {4.8, 3.0}, {1.2, 3.0}, {1.2, 1.0}};
  for (int lap = 0; lap < 2; ++lap)
    for (const auto& c : corners) {
      const double heading = std::atan2(c.y() - t.y, c.x() - t.x);
      auto step = [&](double forward, double turn) {
        t = {t.x + forward * std::cos(t.yaw), t.y + forward * std::sin(t.yaw), wrap_angle(t.yaw + turn)};
        const double f = forward + rng.normal(0, 0.02 * forward), r = turn + rng.normal(0, 0.02 * std::abs(turn) + 0.01 * forward);
        o = {o.x + f * std::cos(o.yaw), o.y + f * std::sin(o.yaw), wrap_angle(o.yaw + r)};
        truth.push_back(t), odometry.push_back(o);
      };
      const double turn = wrap_angle(heading - t.yaw);
      for (int k = 0; k < 4; ++k) step(0, turn / 4);
      const double length = std::hypot(c.x() - t.x, c.y() - t.y);
      const int steps = int(std::ceil(length / 0.1));
      for (int k = 0; k < steps; ++k) step(length / steps, 0);
    }
  std::vector<std::vector<LineFeature>> features;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const auto ranges = cast(room(), truth[k], rng);
    features.push_back(extract_lines(scan_points(ranges.data(), ranges.size(), kAngleMin, kIncrement, kRangeMax, Eigen::Vector2d::Zero()),
                                     LineParams{}, k + 1));
  }
  const SlamResult slam = run_slam(odometry, features, SlamParams{});
  ASSERT_TRUE(slam.solved) << slam.report;
  ASSERT_EQ(slam.trajectory.size(), truth.size());
  double slam_squares = 0, odometry_squares = 0, slam_worst_yaw = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    slam_squares += std::pow(slam.trajectory[k].x - truth[k].x, 2) + std::pow(slam.trajectory[k].y - truth[k].y, 2);
    odometry_squares += std::pow(odometry[k].x - truth[k].x, 2) + std::pow(odometry[k].y - truth[k].y, 2);
    slam_worst_yaw = std::max(slam_worst_yaw, std::abs(wrap_angle(slam.trajectory[k].yaw - truth[k].yaw)));
  }
  const double slam_rms = std::sqrt(slam_squares / double(truth.size())), odometry_rms = std::sqrt(odometry_squares / double(truth.size()));
  EXPECT_LT(slam_rms, 0.02) << "odometry " << odometry_rms;
  EXPECT_LT(slam_rms, odometry_rms / 4);
  EXPECT_LT(slam_worst_yaw, 1.0 * M_PI / 180);
  // Nine walls; the island's and the room's seen from every side, each one landmark (the two
  // halves of the south wall are one line).
  int seen_often = 0;
  for (const auto& l : slam.landmarks) seen_often += l.observations >= 10;
  EXPECT_GE(seen_often, 7);
  EXPECT_LE(seen_often, 9);
}

TEST(Slam, WithoutLinesTheTrajectoryIsTheOdometry) {
  const std::vector<Pose2d> odometry{{0, 0, 0}, {0.1, 0, 0}, {0.2, 0.01, 0.05}};
  const SlamResult slam = run_slam(odometry, std::vector<std::vector<LineFeature>>(3), SlamParams{});
  ASSERT_EQ(slam.trajectory.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(slam.trajectory[k].x, odometry[k].x, 1e-9);
    EXPECT_NEAR(slam.trajectory[k].y, odometry[k].y, 1e-9);
    EXPECT_NEAR(slam.trajectory[k].yaw, odometry[k].yaw, 1e-9);
  }
  EXPECT_TRUE(slam.landmarks.empty());
}

}  // namespace
}  // namespace semap::slam
