// Algorithm 1 against simulated mechanisms, and the drive with its base laser and odometry.
#include <gtest/gtest.h>

#include <cmath>

#include "episodes.hpp"
#include "kitchen.hpp"
#include "path.hpp"
#include "raycaster.hpp"
#include "truth.hpp"

namespace semap::simulate {
namespace {

struct Front {
  int joint = -1;
  Eigen::Vector3d grasp;
  TruthObject object;
};

// The first front of the given joint type in the default generated kitchen, with its handle.
Front find_front(const Scene& scene, const std::string& type) {
  const auto objects = truth_objects(scene);
  for (const auto& h : objects) {
    if (h.type != ObjectType::Handle || h.parent < 0 || !objects[h.parent].joint || objects[h.parent].joint->type != type) continue;
    Front f;
    f.object = objects[h.parent];
    f.grasp = h.pose.translation();
    for (std::size_t j = 0; j < scene.joints.size(); ++j)
      if (scene.joints[j].name == f.object.joint->name) f.joint = int(j);
    return f;
  }
  return {};
}

TEST(Algorithm1, DrawerPullEndsNearTheLimitOnAStraightLine) {
  Scene scene = generate_kitchen({});
  const Front f = find_front(scene, "prismatic");
  ASSERT_GE(f.joint, 0);
  PullParams p;
  const auto direction = opening_direction(scene, f.joint, scene.joints[f.joint].child, f.grasp);
  const auto result = pull_with_algorithm1(scene, f.joint, f.grasp, direction, p, 3);
  const double upper = scene.joints[f.joint].upper;
  EXPECT_NEAR(result.final_value, upper, 0.02);
  EXPECT_FALSE(result.slipped);
  ASSERT_GE(result.trajectory.size(), 40u);  // about one sample per centimetre
  // Straight: every sample within a few noise sigmas of the line along the true axis.
  const Eigen::Vector3d axis = f.object.joint->axis;
  for (const auto& x : result.trajectory) {
    const Eigen::Vector3d d = x - f.grasp;
    EXPECT_LT((d - d.dot(axis) * axis).norm(), 5 * p.position_sigma * std::sqrt(3.0));
  }
  EXPECT_NEAR((result.trajectory.back() - f.grasp).dot(axis), upper, 0.03);
}

TEST(Algorithm1, DoorPullFollowsAnArcOfTheDoorsRadius) {
  Scene scene = generate_kitchen({});
  const Front f = find_front(scene, "revolute");
  ASSERT_GE(f.joint, 0);
  const Eigen::Vector3d axis = f.object.joint->axis, origin = f.object.joint->origin;
  auto radius = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d d = x - origin;
    return (d - d.dot(axis) * axis).norm();
  };
  const double r = radius(f.grasp);
  ASSERT_GT(r, 0.2);
  PullParams p;
  const auto direction = opening_direction(scene, f.joint, scene.joints[f.joint].child, f.grasp);
  const auto result = pull_with_algorithm1(scene, f.joint, f.grasp, direction, p, 4);
  EXPECT_GT(result.final_value, scene.joints[f.joint].upper - 0.15);  // opened nearly to the limit
  for (const auto& x : result.trajectory) EXPECT_NEAR(radius(x), r, 5 * p.position_sigma * std::sqrt(3.0));
  // The arc spans the opening angle.
  const Eigen::Vector3d a = (f.grasp - origin) - (f.grasp - origin).dot(axis) * axis;
  const Eigen::Vector3d b = (result.trajectory.back() - origin) - (result.trajectory.back() - origin).dot(axis) * axis;
  EXPECT_NEAR(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)), result.final_value, 0.05);
}

TEST(Algorithm1, ASlippingGraspEndsThePull) {
  Scene scene = generate_kitchen({});
  const Front f = find_front(scene, "prismatic");
  PullParams p;
  p.slip_probability = 1.0;
  const auto result = pull_with_algorithm1(scene, f.joint, f.grasp, f.object.joint->axis, p, 1);
  EXPECT_TRUE(result.slipped);
  EXPECT_EQ(result.trajectory.size(), 1u);
  EXPECT_EQ(result.final_value, 0.0);
}

TEST(Drive, PathStaysClearOdometryDriftsAndScansMatchTheRoom) {
  const Scene scene = generate_kitchen({});
  const RayCaster caster(scene);
  const auto poses = choose_scan_poses(scene, 6, 0.45, 2);
  PathParams p;
  const auto drive = drive_through(scene, caster, poses, p, 5);
  ASSERT_EQ(drive.scan_sample.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto& s = drive.samples[std::size_t(drive.scan_sample[i])];
    EXPECT_NEAR(s.truth.x, poses[i].x, 1e-9);
    EXPECT_NEAR(s.truth.y, poses[i].y, 1e-9);
    EXPECT_NEAR(std::remainder(s.truth.yaw - poses[i].yaw, 2 * M_PI), 0, 1e-9);
  }
  const FloorGrid grid = floor_grid(scene, 0.1);
  const auto mask = clearance_mask(grid, 0.3);
  double drift = 0;
  for (const auto& s : drive.samples) {
    const int ix = int((s.truth.x - grid.origin.x()) / 0.1), iy = int((s.truth.y - grid.origin.y()) / 0.1);
    EXPECT_TRUE(mask[std::size_t(iy) * grid.nx + ix]) << s.truth.x << " " << s.truth.y;
    drift = std::max(drift, std::hypot(s.odometry.x - s.truth.x, s.odometry.y - s.truth.y));
  }
  EXPECT_EQ(drive.samples.front().odometry.x, drive.samples.front().truth.x);
  EXPECT_GT(drift, 0.01);  // odometry drifts...
  EXPECT_LT(drift, 1.0);   // ...by the configured few percent, not wildly
  // A beam's range is the distance to what it hits, within the range noise.
  const auto& s = drive.samples[drive.samples.size() / 2];
  const Eigen::Vector3f origin = (to_isometry(s.truth) * p.laser).cast<float>();
  int checked = 0;
  for (int b = 0; b < p.beams; b += 97) {
    const double a = s.truth.yaw + (-135.0 + 0.25 * b) * M_PI / 180;
    Hit hit;
    ASSERT_TRUE(caster.cast(origin, Eigen::Vector3f(float(std::cos(a)), float(std::sin(a)), 0), 0, 30, hit));
    EXPECT_NEAR(s.ranges[std::size_t(b)], hit.distance, 5 * p.range_sigma);
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

// The exploration loop drives through the poses so far after every scan: the drive through the
// first poses is the start of the drive through more, so an earlier scan's guess does not move.
TEST(Drive, TheDriveThroughTheFirstPosesIsTheStartOfTheDriveThroughMore) {
  const Scene scene = generate_kitchen({});
  const RayCaster caster(scene);
  const auto poses = choose_scan_poses(scene, 4, 0.45, 3);
  const std::vector<Pose2> first(poses.begin(), poses.begin() + 3);
  const auto shorter = drive_through(scene, caster, first, PathParams{}, 7), longer = drive_through(scene, caster, poses, PathParams{}, 7);
  ASSERT_GT(longer.samples.size(), shorter.samples.size());
  for (std::size_t k = 0; k < shorter.samples.size(); ++k) {
    EXPECT_EQ(shorter.samples[k].odometry.x, longer.samples[k].odometry.x) << k;
    EXPECT_EQ(shorter.samples[k].odometry.yaw, longer.samples[k].odometry.yaw) << k;
    EXPECT_EQ(shorter.samples[k].ranges, longer.samples[k].ranges) << k;
  }
  EXPECT_EQ(std::vector<std::int64_t>(longer.scan_sample.begin(), longer.scan_sample.begin() + 3), shorter.scan_sample);
  // Another dataset seed drives with other noise.
  EXPECT_NE(drive_through(scene, caster, first, PathParams{}, 8).samples.back().odometry.x, shorter.samples.back().odometry.x);
}

}  // namespace
}  // namespace semap::simulate
