// semap-colorize on a simulated kitchen: most points coloured, each object's colour consistent,
// handles distinguishable from the fronts they sit on (what colour segmentation needs).
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "semap/common/hdf5.hpp"
#include "semap/common/pcd_io.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

using testing::bin;
using testing::run;

class ColorizeE2E : public testing::TempDirTest {};

TEST_F(ColorizeE2E, ColoursFollowTheObjectsOfTheSimulatedKitchen) {
  ASSERT_EQ(run({bin("semap-simulate"), "--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string(), "--seed", "3",
                 "--set", "interactions=0", "--out", "dataset=" + (dir / "ds").string()})
                .exit_code,
            0);
  const auto r = run({bin("semap-colorize"), "--in", "dataset=" + (dir / "ds").string(), "--out", "clouds=" + (dir / "clouds").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const auto truth = nlohmann::json::parse(testing::read_text(dir / "ds/truth.json"));
  // Per object: the colours of its coloured points, over every scan.
  std::map<int, std::vector<Eigen::Vector3d>> colours;
  std::size_t points = 0, seen = 0;
  for (int s = 0; s < 3; ++s) {
    const std::string name = "scan_00" + std::to_string(s);
    const PointCloud cloud = read_pcd(dir / "clouds" / (name + ".pcd"));
    const H5File labels = H5File::open_read(dir / "ds/truth" / (name + ".h5"));
    std::vector<std::int32_t> object;
    for (std::size_t k = 0; k < labels.list("/sweeps").size(); ++k) {
      const auto part = labels.read<std::int32_t>("/sweeps/" + std::to_string(k) + "/object").data;
      object.insert(object.end(), part.begin(), part.end());
    }
    ASSERT_EQ(object.size(), cloud.size());  // sweeps merged in order, point for point
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      ++points;
      if (!(cloud.flags[i] & kFlagColourSeen)) continue;
      ++seen;
      if (object[i] >= 0)
        colours[object[i]].emplace_back((cloud.rgb[i] >> 16) & 255, (cloud.rgb[i] >> 8) & 255, cloud.rgb[i] & 255);
    }
  }
  EXPECT_GT(double(seen), 0.8 * double(points));
  auto mean = [](const std::vector<Eigen::Vector3d>& v) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& c : v) m += c;
    return Eigen::Vector3d(m / double(v.size()));
  };
  int compared = 0;
  for (const auto& [o, cs] : colours) {
    const auto& obj = truth["objects"][std::size_t(o)];
    if (obj["type"] != "handle" || cs.size() < 20 || obj["parent"].is_null()) continue;
    int parent = -1;
    for (std::size_t k = 0; k < truth["objects"].size(); ++k)
      if (truth["objects"][k]["id"] == obj["parent"]) parent = int(k);
    if (!colours.count(parent) || colours[parent].size() < 100) continue;
    // Most of a handle's points carry the handle's colour, not its front's.
    const Eigen::Vector3d handle = mean(cs), front = mean(colours[parent]);
    EXPECT_GT((handle - front).norm(), 40.0) << obj["id"];
    ++compared;
  }
  EXPECT_GE(compared, 1);
  for (const auto& [o, cs] : colours) {
    if (cs.size() < 200 || truth["objects"][std::size_t(o)]["type"] == "handle") continue;
    // One material per object: colour spread is shading and noise, not other objects. Since the
    // scan poses spread over the whole free floor (2026-12-22; before, this seed's three sat in
    // an 8-cell pocket), 79 to 93 % of an object's points lie within 60 grey levels of its mean on
    // seeds 1 to 4 (10 cm floor grid): steel seen at grazing angles shades dark, and a top
    // drawer's upper edge takes the overhanging counter's colour.
    // A point far from the mean in grey levels but of the mean's chromaticity (within 0.03) is the
    // same material shaded: the oven door's steel at the 5 cm floor grid's poses is 73 % within 60
    // levels, and its other points are darker steel, not another object's colour.
    const Eigen::Vector3d m = mean(cs);
    const Eigen::Vector3d m_chroma = m / std::max(m.sum(), 1.0);
    std::size_t near = 0;
    for (const auto& c : cs) near += (c - m).norm() < 60 || (c.sum() > 30 && (c / c.sum() - m_chroma).norm() < 0.03);
    EXPECT_GT(double(near), 0.75 * double(cs.size())) << truth["objects"][std::size_t(o)]["id"];
  }
}

// The front half as the main job runs it: dataset -> coloured clouds -> preprocessed clouds.
TEST_F(ColorizeE2E, ColouredCloudsPreprocessAsAFolder) {
  ASSERT_EQ(run({bin("semap-simulate"), "--config", (testing::source_dir() / "configs/datasets/kitchen-small.toml").string(), "--set",
                 "interactions=0", "--out", "dataset=" + (dir / "ds").string()})
                .exit_code,
            0);
  ASSERT_EQ(run({bin("semap-colorize"), "--in", "dataset=" + (dir / "ds").string(), "--out", "clouds=" + (dir / "c").string()}).exit_code, 0);
  const auto r = run({bin("semap-preprocess"), "--set", "voxel_size=0.02", "--in", "clouds=" + (dir / "c").string(), "--out",
                      "clouds=" + (dir / "p").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const char* name : {"scan_000.pcd", "scan_001.pcd", "scan_002.pcd"}) {
    const PointCloud coloured = read_pcd(dir / "c" / name), pre = read_pcd(dir / "p" / name);
    ASSERT_TRUE(pre.has_normals() && pre.has_rgb()) << name;
    EXPECT_LT(pre.size(), coloured.size());
    EXPECT_GT(pre.size(), coloured.size() / 4);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "p" / "provenance.toml"));
  const auto mixed = run({bin("semap-preprocess"), "--in", "clouds=" + (dir / "c").string(), "--out", "cloud=" + (dir / "x.pcd").string()});
  EXPECT_EQ(mixed.exit_code, 2);
  EXPECT_NE(mixed.stderr_text.find("--in clouds goes with --out clouds=DIR"), std::string::npos) << mixed.stderr_text;
}

TEST_F(ColorizeE2E, WrongInputsExitTwo) {
  const auto r = run({bin("semap-colorize"), "--in", "dataset=" + dir.string(), "--out", "clouds=" + (dir / "c").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.stderr_text.find("no .h5 files in scans/"), std::string::npos) << r.stderr_text;
  const auto both = run({bin("semap-colorize"), "--in", "dataset=" + dir.string(), "--out", "cloud=" + (dir / "c.pcd").string()});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.stderr_text.find("--in dataset goes with --out clouds"), std::string::npos) << both.stderr_text;
}

}  // namespace
}  // namespace semap
