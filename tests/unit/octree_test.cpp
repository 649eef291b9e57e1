// The occupancy octree: semap's parallel insertion gives OctoMap's insertPointCloud's voxel
// states; fringe voxels are free voxels beside unknown space, in the height band.
#include <gtest/gtest.h>

#include <cmath>

#include "occupancy.hpp"
#include "semap/common/random.hpp"

namespace semap::octree {
namespace {

// A closed room 4 x 3 x 2.5 m, a laser at `origin` seeing its walls, floor and ceiling within
// tilts of +-`tilt` degrees, with 1 cm range noise.
SweepRays sweep_of_room(const Eigen::Vector3d& origin, double tilt, Rng& rng) {
  SweepRays s;
  s.origin = origin;
  const Eigen::Vector3d lo(0, 0, 0), hi(4, 3, 2.5);
  for (double t = -tilt; t <= tilt; t += 2)
    for (double a = -180; a < 180; a += 1) {
      const Eigen::Vector3d d(std::cos(t * M_PI / 180) * std::cos(a * M_PI / 180), std::cos(t * M_PI / 180) * std::sin(a * M_PI / 180),
                              std::sin(t * M_PI / 180));
      double range = 1e9;
      for (int k = 0; k < 3; ++k) {
        if (std::abs(d[k]) < 1e-9) continue;
        range = std::min(range, ((d[k] > 0 ? hi[k] : lo[k]) - origin[k]) / d[k]);
      }
      s.points.push_back((origin + (range + rng.normal(0, 0.01)) * d).cast<float>());
    }
  return s;
}

TEST(Octree, ParallelInsertionGivesInsertPointCloudsVoxelStates) {
  Rng rng(3);
  const std::vector<SweepRays> scan = {sweep_of_room({1.0, 1.0, 1.2}, 40, rng), sweep_of_room({3.0, 2.0, 1.2}, 40, rng)};
  octomap::OcTree ours(0.05), theirs(0.05);
  insert_scan(ours, scan);
  insert_scan_octomap(theirs, scan);
  const Agreement a = compare_trees(ours, theirs);
  EXPECT_GT(a.compared, 10000u);
  EXPECT_EQ(a.differing, 0u);
  // Both scans at once through the dense grid: the same states again.
  octomap::OcTree batch(0.05);
  insert_scans(batch, {{scan[0]}, {scan[1]}});
  const Agreement b = compare_trees(batch, theirs);
  EXPECT_GT(b.compared, 10000u);
  EXPECT_EQ(b.differing, 0u);
  const VoxelCounts c = count_voxels(ours);
  EXPECT_GT(c.free, 50000u);  // the room's air the rays crossed
  EXPECT_GT(c.occupied, 1000u);
}

TEST(Octree, FringeIsFreeSpaceBesideUnknownWithinTheHeightBand) {
  Rng rng(4);
  octomap::OcTree tree(0.1);
  insert_scan(tree, {sweep_of_room({2.0, 1.5, 1.2}, 20, rng)});  // floor and ceiling unseen: unknown above and below the fan
  FringeParams params;
  params.min_height = 0.3;
  params.max_height = 2.0;
  const auto fringe = fringe_voxels(tree, params);
  ASSERT_FALSE(fringe.empty());
  for (const auto& p : fringe) {
    EXPECT_GE(p.z(), 0.3);
    EXPECT_LE(p.z(), 2.0);
    const auto* node = tree.search(p.x(), p.y(), p.z());
    ASSERT_NE(node, nullptr);
    EXPECT_FALSE(tree.isNodeOccupied(node));
    int unknown = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (dx || dy || dz) unknown += tree.search(p.x() + 0.1 * dx, p.y() + 0.1 * dy, p.z() + 0.1 * dz) == nullptr;
    EXPECT_GE(unknown, params.min_unknown_neighbours);
  }
  EXPECT_EQ(fringe, fringe_voxels(tree, params));  // the same list, in the same order
  // The same room seen everywhere (floor to ceiling) has no fringe left in the band.
  octomap::OcTree full(0.1);
  for (const auto& o : {Eigen::Vector3d(1, 1, 1.2), Eigen::Vector3d(3, 2, 1.2), Eigen::Vector3d(2, 1.5, 0.5), Eigen::Vector3d(2, 1.5, 2.0)})
    insert_scan(full, {sweep_of_room(o, 89, rng)});
  EXPECT_LT(fringe_voxels(full, params).size(), fringe.size() / 10);
}

}  // namespace
}  // namespace semap::octree
