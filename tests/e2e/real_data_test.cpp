// Real laser data through semap-preprocess: PCL's room scan (binary_compressed, 112 586
// points from a real scanner). Skips when the data mirror is not beside the checkout.
#include <gtest/gtest.h>

#include <cmath>

#include "semap/common/pcd_io.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

class RealData : public testing::TempDirTest {};

TEST_F(RealData, PreprocessesPclsRoomScan) {
  const auto scan = testing::mirror_file("PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/tutorials/room_scan1.pcd");
  if (scan.empty()) GTEST_SKIP() << "real-data mirror not found";
  const auto r = testing::run({testing::bin("semap-preprocess").string(), "--config", (testing::source_dir() / "configs/blodow2011.toml").string(),
                               "--in", "cloud=" + scan.string(), "--out", "cloud=" + (dir / "room.pcd").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const PointCloud out = read_pcd(dir / "room.pcd");
  EXPECT_GT(out.size(), 112586u * 8 / 10);  // outlier removal takes a few percent, not most
  EXPECT_LT(out.size(), 112586u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_TRUE(out.normals[i].allFinite()) << i;
    ASSERT_NEAR(out.normals[i].norm(), 1.f, 1e-4f) << i;
    ASSERT_GE(out.curvature[i], 0.f);
    ASSERT_LE(out.curvature[i], 1.f / 3.f + 1e-6f);  // lambda0 / sum is at most a third
  }
}

}  // namespace
}  // namespace semap
