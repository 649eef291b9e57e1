// The next best view: the kernel's shape, costmaps that are zero where the robot cannot stand,
// and views that look at the unknown rather than away from it.
#include <gtest/gtest.h>

#include <cmath>

#include "nbv.hpp"
#include "occupancy.hpp"

namespace semap::nbv {
namespace {

TEST(Nbv, TheKernelSeesTargetsInItsRingAndFieldOfView) {
  const Params p;
  EXPECT_EQ(kernel(-2.0, 0, 0, p), 2.0);   // 2 m ahead (the robot behind the target, facing +x)
  EXPECT_EQ(kernel(-3.5, 0, 0, p), 1.0);   // beyond the inner band
  EXPECT_EQ(kernel(-0.5, 0, 0, p), 0.0);   // closer than d_min
  EXPECT_EQ(kernel(-4.5, 0, 0, p), 0.0);   // beyond d_max
  EXPECT_EQ(kernel(2.0, 0, 0, p), 0.0);    // behind the robot (outside its 270 degrees)
  EXPECT_EQ(kernel(-1.5, -1.5, 0, p), 2.0);  // 45 degrees off the heading, 2.1 m: the inner band
  EXPECT_EQ(kernel(0.0, -2.0, 0, p), 1.0);   // 90 degrees off: in the laser's view, outside +-60
}

// A room 6 x 4 m with floor, walls and ceiling seen from its west half only: the east half is
// unknown, its boundary is fringe.
struct Room {
  octomap::OcTree tree{0.1};
  std::vector<Eigen::Vector3d> fringe;
};

// Where rays from `origin` over the tilts (degrees, from `tilt_min` to `tilt_max` in steps of
// `tilt_step`) and a whole turn of azimuth (1 degree apart) meet the 6 x 4 x 2.5 m room's
// floor, walls and ceiling; returns west of `max_x` only.
octree::SweepRays room_sweep(const Eigen::Vector3d& origin, double tilt_min, double tilt_max, double tilt_step, double max_x) {
  octree::SweepRays s;
  s.origin = origin;
  for (double t = tilt_min; t <= tilt_max; t += tilt_step)
    for (double a = -180; a < 180; a += 1) {
      const Eigen::Vector3d d(std::cos(t * M_PI / 180) * std::cos(a * M_PI / 180), std::cos(t * M_PI / 180) * std::sin(a * M_PI / 180), std::sin(t * M_PI / 180));
      double range = 1e9;
      const Eigen::Vector3d lo(0, 0, 0), hi(6, 4, 2.5);
      for (int k = 0; k < 3; ++k)
        if (std::abs(d[k]) > 1e-9) range = std::min(range, ((d[k] > 0 ? hi[k] : lo[k]) - s.origin[k]) / d[k]);
      const Eigen::Vector3d p = s.origin + range * d;
      if (p.x() <= max_x) s.points.push_back(p.cast<float>());
    }
  return s;
}

Room half_seen_room() {
  Room r;
  // The east half returned nothing (out of this scan's view).
  octree::insert_scans(r.tree, {{room_sweep({1.5, 2.0, 1.2}, -60, 60, 2, 3.0)}});
  octree::FringeParams fp;
  fp.min_height = 0.2;
  r.fringe = octree::fringe_voxels(r.tree, fp);
  return r;
}

TEST(Nbv, CostIsZeroWhereTheRobotCannotStandAndTheBestViewLooksAtTheFringe) {
  const Room room = half_seen_room();
  ASSERT_FALSE(room.fringe.empty());
  Params p;
  const Costmaps m = costmaps(room.tree, room.fringe, p);
  std::size_t navigable = 0;
  for (int y = 0; y < m.ny; ++y)
    for (int x = 0; x < m.nx; ++x) {
      const bool nav = m.navigable[std::size_t(y) * std::size_t(m.nx) + std::size_t(x)];
      navigable += nav;
      for (int k = 0; k < m.orientations; ++k)
        if (!nav) EXPECT_EQ(m.cost[m.at(k, y, x)], 0.0f);
    }
  EXPECT_GT(navigable, 100u);
  const auto views = rank_views(room.tree, room.fringe, m, p, 1);
  ASSERT_FALSE(views.empty());
  for (std::size_t i = 1; i < views.size(); ++i) EXPECT_GE(views[i - 1].score, views[i].score);
  // The best view sees fringe and looks east, towards the unknown half (within 90 degrees).
  EXPECT_GT(views[0].fringe_seen, 0);
  EXPECT_GT(std::cos(views[0].yaw), 0.0) << views[0].yaw;
  // Deterministic for a seed.
  const auto again = rank_views(room.tree, room.fringe, m, p, 1);
  ASSERT_EQ(again.size(), views.size());
  for (std::size_t i = 0; i < views.size(); ++i) EXPECT_EQ(again[i].score, views[i].score);
}

// Volumetric gain: the unknown space the rays cross, and of it the voxels beside a seen surface.
TEST(Nbv, UnknownAndSurfaceScoresLookAtTheUnseenHalfAndCountNestedSets) {
  const Room room = half_seen_room();
  Params p;
  p.score = "unknown";
  const Costmaps m = costmaps(room.tree, room.fringe, p);
  const auto unknown = rank_views(room.tree, room.fringe, m, p, 1);
  p.score = "surface";
  const auto surface = rank_views(room.tree, room.fringe, m, p, 1);
  ASSERT_FALSE(unknown.empty());
  ASSERT_EQ(surface.size(), unknown.size());  // the same sampled views, ranked another way
  for (const auto* views : {&unknown, &surface}) {
    for (std::size_t i = 1; i < views->size(); ++i) EXPECT_GE((*views)[i - 1].score, (*views)[i].score);
    EXPECT_GT(views->front().unknown_seen, 0);
    // The laser's blind quarter behind it does not face the unknown east.
    EXPECT_GT(std::cos(views->front().yaw), -std::cos(M_PI / 4)) << views->front().yaw;
  }
  std::size_t compared = 0;
  for (const auto& s : surface)
    for (const auto& u : unknown)
      if (s.x == u.x && s.y == u.y && s.yaw == u.yaw) {
        EXPECT_LE(s.unknown_seen, u.unknown_seen);  // beside a surface is a part of all unknown
        EXPECT_EQ(s.occupied_seen, u.occupied_seen);
        ++compared;
      }
  EXPECT_EQ(compared, surface.size());
}

// A laser 1.2 m up tilting +-45 degrees sees no floor within 1.2 m of itself: that disc is
// unseen surface for the "surface" score, all of it and not only its rim, while the floor its
// lines reached is not.
TEST(Nbv, TheFloorUnderTheLasersBlindConeIsUnseenSurfaceAllOfIt) {
  octomap::OcTree tree(0.1);
  octree::insert_scans(tree, {{room_sweep({3.0, 2.0, 1.2}, -45, 45, 1, 6.0)}});
  const VoxelKeys unseen = unseen_surface(tree, 2.2);
  std::size_t blind = 0, blind_unseen = 0, reached = 0, reached_unseen = 0;
  for (double x = 0.05; x < 6; x += 0.1)
    for (double y = 0.05; y < 4; y += 0.1) {
      const double d = std::hypot(x - 3.0, y - 2.0);
      const bool counted = unseen.count(tree.coordToKey(x, y, 0.05)) > 0;
      if (d < 1.0) ++blind, blind_unseen += counted;
      if (d > 1.4 && d < 2.0) ++reached, reached_unseen += counted;
    }
  EXPECT_GT(blind, 250u);
  EXPECT_EQ(blind_unseen, blind);  // the whole disc, not a ring at its rim
  EXPECT_GT(reached, 250u);
  EXPECT_EQ(reached_unseen, 0u);
  // Views that see the disc count it: the best of them sees more unseen floor than its rim holds.
  Params p;
  p.score = "surface";
  p.sweeps = 4;
  const Costmaps m = costmaps(tree, {Eigen::Vector3d(3.0, 2.0, 0.5)}, p);
  const auto views = rank_views(tree, {Eigen::Vector3d(3.0, 2.0, 0.5)}, m, p, 1);
  ASSERT_FALSE(views.empty());
  EXPECT_GT(views.front().unknown_seen, int(2 * M_PI * 1.2 / 0.1));
}

// A robot that turns in place between sweeps (semap-simulate's 4 per pose) sees all round:
// one view per cell, and from a cell at least what its first fan alone sees.
TEST(Nbv, SweepsAllRoundGiveOneViewPerCellSeeingWhatTheFirstFanSeesAndMore) {
  const Room room = half_seen_room();
  Params p;
  p.score = "unknown";
  const Costmaps m = costmaps(room.tree, room.fringe, p);
  const auto one_fan = rank_views(room.tree, room.fringe, m, p, 1);
  p.sweeps = 4;
  const auto all_round = rank_views(room.tree, room.fringe, m, p, 1);
  ASSERT_FALSE(all_round.empty());
  for (std::size_t i = 0; i < all_round.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) EXPECT_FALSE(all_round[i].x == all_round[j].x && all_round[i].y == all_round[j].y);
  std::size_t compared = 0, more = 0;
  for (const auto& a : all_round)
    for (const auto& o : one_fan)
      if (a.x == o.x && a.y == o.y && a.yaw == o.yaw) {
        EXPECT_GE(a.unknown_seen, o.unknown_seen);
        EXPECT_GE(a.occupied_seen, o.occupied_seen);
        more += a.occupied_seen > o.occupied_seen;
        ++compared;
      }
  EXPECT_GT(compared, 5u);
  EXPECT_GT(more, 0u);  // the quarter behind the fan holds walls too
}

}  // namespace
}  // namespace semap::nbv
