// semap-planes, semap-fixtures and semap-fronts as a user runs them: on a synthetic room (known
// geometry), byte-identical reruns at any thread count, the bad inputs of issue 5, and real
// data (PCL's plane test cloud, PCL's colour region-growing scene).
#include <gtest/gtest.h>

#include <map>

#include "fixtures.hpp"
#include "fronts.hpp"
#include "plane_set.hpp"
#include "semap/common/geometry.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/pcd_io.hpp"
#include "synthetic_room.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using testing::bin;
using testing::run;

void expect_same_datasets(const fs::path& a, const fs::path& b) {
  const H5File fa = H5File::open_read(a), fb = H5File::open_read(b);
  const auto da = fa.datasets(), db = fb.datasets();
  ASSERT_EQ(da.size(), db.size()) << a;
  for (const auto& d : da) {
    if (d.type == "float64") EXPECT_EQ(fa.read<double>(d.path).data, fb.read<double>(d.path).data) << a << d.path;
    else if (d.type == "int32") EXPECT_EQ(fa.read<std::int32_t>(d.path).data, fb.read<std::int32_t>(d.path).data) << a << d.path;
    else if (d.type == "uint32") EXPECT_EQ(fa.read<std::uint32_t>(d.path).data, fb.read<std::uint32_t>(d.path).data) << a << d.path;
    else if (d.type == "int64") EXPECT_EQ(fa.read<std::int64_t>(d.path).data, fb.read<std::int64_t>(d.path).data) << a << d.path;
    else ADD_FAILURE() << "unexpected type " << d.type << " of " << d.path;
  }
}

class InterpretationE2E : public testing::TempDirTest {
 protected:
  fs::path write_cloud(const PointCloud& cloud, const std::string& name) {
    const fs::path path = dir / name;
    testing::write_text(path, encode_pcd(cloud, PcdFormat::BinaryCompressed));
    return path;
  }
  ProcessResult planes(const fs::path& cloud, const fs::path& out, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {bin("semap-planes"), "--in", "cloud=" + cloud.string(), "--out", "planes=" + out.string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run(argv);
  }
  ProcessResult fixtures(const fs::path& cloud, const fs::path& planes_file, const fs::path& out, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {bin("semap-fixtures"), "--in", "cloud=" + cloud.string(), "--in", "planes=" + planes_file.string(),
                                     "--out", "fixtures=" + out.string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run(argv);
  }
  ProcessResult fronts(const fs::path& cloud, const fs::path& planes_file, const fs::path& fixtures_file, const std::string& tag,
                       const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {bin("semap-fronts"), "--in", "cloud=" + cloud.string(), "--in", "planes=" + planes_file.string(),
                                     "--in", "fixtures=" + fixtures_file.string(), "--out", "hypotheses=" + (dir / (tag + "hyp.h5")).string(),
                                     "--out", "picture=" + (dir / (tag + "fronts.png")).string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run(argv);
  }
};

TEST_F(InterpretationE2E, TheRoomIsInterpretedAndRerunsAreByteIdentical) {
  const auto room = testing::synthetic_room(0.3);
  const fs::path cloud = write_cloud(room.cloud, "room.pcd");
  for (const std::string threads : {"1", "2"}) {
    const std::vector<std::string> t = {"--threads", threads};
    const auto p = planes(cloud, dir / ("planes" + threads + ".h5"), t);
    ASSERT_EQ(p.exit_code, 0) << p.stderr_text;
    const auto f = fixtures(cloud, dir / ("planes" + threads + ".h5"), dir / ("fixtures" + threads + ".h5"), t);
    ASSERT_EQ(f.exit_code, 0) << f.stderr_text;
    const auto h = fronts(cloud, dir / ("planes" + threads + ".h5"), dir / ("fixtures" + threads + ".h5"), threads, t);
    ASSERT_EQ(h.exit_code, 0) << h.stderr_text;
  }
  // The same content at 1 and 2 threads (the files differ only in their provenance).
  for (const std::string file : {"planes%.h5", "fixtures%.h5", "%hyp.h5"}) {
    auto name = [&](const std::string& t) { std::string s = file; return s.replace(s.find('%'), 1, t); };
    expect_same_datasets(dir / name("1"), dir / name("2"));
  }
  EXPECT_EQ(testing::read_text(dir / "1fronts.png"), testing::read_text(dir / "2fronts.png"));
  const auto set = planes::read_plane_set(dir / "planes1.h5");
  EXPECT_EQ(set.with_label(planes::Label::Wall).size(), 4u);
  EXPECT_EQ(set.with_label(planes::Label::CounterTop).size(), 1u);
  const auto found = fixtures::read_fixture_set(dir / "fixtures1.h5");
  EXPECT_EQ(found.handles.size(), 2u);
  EXPECT_EQ(found.knobs.size(), 1u);
  const auto hypotheses = fronts::read_hypotheses(dir / "1hyp.h5");
  ASSERT_EQ(hypotheses.size(), 2u);
  for (const auto& h : hypotheses) EXPECT_NEAR((h.corners[1] - h.corners[0]).norm(), 1.0, 0.03);
  EXPECT_GT(fs::file_size(dir / "1fronts.png"), 1000u);
}

TEST_F(InterpretationE2E, WithoutColourFrontsGrowByGeometryAndSaySo) {
  auto room = testing::synthetic_room();
  room.cloud.rgb.clear();
  const fs::path cloud = write_cloud(room.cloud, "grey.pcd");
  ASSERT_EQ(planes(cloud, dir / "planes.h5").exit_code, 0);
  ASSERT_EQ(fixtures(cloud, dir / "planes.h5", dir / "fixtures.h5").exit_code, 0);
  const auto h = fronts(cloud, dir / "planes.h5", dir / "fixtures.h5", "");
  ASSERT_EQ(h.exit_code, 0) << h.stderr_text;
  EXPECT_NE(h.stderr_text.find("no colour"), std::string::npos);
  const H5File file = H5File::open_read(dir / "hyp.h5");
  EXPECT_EQ(file.integer_attribute("/", "used_colour"), 0);
  const auto hypotheses = fronts::read_hypotheses(dir / "hyp.h5");
  ASSERT_EQ(hypotheses.size(), 1u);  // the whole front plane: geometry cannot split it
  EXPECT_TRUE(hypotheses[0].ambiguous);
}

TEST_F(InterpretationE2E, WithoutNormalsPlanesEstimatesThem) {
  auto room = testing::synthetic_room();
  room.cloud.normals.clear();
  const fs::path cloud = write_cloud(room.cloud, "xyz.pcd");
  const auto p = planes(cloud, dir / "planes.h5");
  ASSERT_EQ(p.exit_code, 0) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("no normals"), std::string::npos);
  const auto set = planes::read_plane_set(dir / "planes.h5");
  EXPECT_TRUE(set.normals_estimated);
  EXPECT_GE(set.planes.size(), 6u);  // floor, ceiling, walls at least (which is up is a guess)
}

TEST_F(InterpretationE2E, WithoutAFloorAndOnOnePlaneTheOutputIsEmptyButValid) {
  PointCloud wall;
  Rng rng(5);
  testing::add_rectangle(wall, {0, 0, 0}, {3, 0, 0}, {0, 0, 2.5}, {0, 1, 0}, 0.03, pack_rgb(200, 200, 200), rng, 0.002);
  const fs::path cloud = write_cloud(wall, "wall.pcd");
  const auto p = planes(cloud, dir / "planes.h5");
  ASSERT_EQ(p.exit_code, 0) << p.stderr_text;
  EXPECT_NE(p.stderr_text.find("no floor"), std::string::npos);
  const auto set = planes::read_plane_set(dir / "planes.h5");
  ASSERT_EQ(set.planes.size(), 1u);
  EXPECT_EQ(set.planes[0].label, planes::Label::Wall);  // 2.5 m tall without a ceiling
  const auto f = fixtures(cloud, dir / "planes.h5", dir / "fixtures.h5");
  ASSERT_EQ(f.exit_code, 0) << f.stderr_text;
  EXPECT_NE(f.stderr_text.find("no plane is labelled front"), std::string::npos);
  EXPECT_TRUE(fixtures::read_fixture_set(dir / "fixtures.h5").handles.empty());
  ASSERT_EQ(fronts(cloud, dir / "planes.h5", dir / "fixtures.h5", "").exit_code, 0);
  EXPECT_TRUE(fronts::read_hypotheses(dir / "hyp.h5").empty());
}

TEST_F(InterpretationE2E, BadInputsAreOneLineErrorsAndLeaveEarlierOutputs) {
  const auto room = testing::synthetic_room();
  const fs::path cloud = write_cloud(room.cloud, "room.pcd");
  ASSERT_EQ(planes(cloud, dir / "planes.h5").exit_code, 0);
  ASSERT_EQ(fixtures(cloud, dir / "planes.h5", dir / "fixtures.h5").exit_code, 0);
  const std::string before = testing::read_text(dir / "fixtures.h5");
  // Planes of another cloud.
  PointCloud other = room.cloud;
  other.points.resize(other.size() / 2);
  other.normals.resize(other.size());
  other.rgb.resize(other.size());
  const fs::path half = write_cloud(other, "half.pcd");
  const auto r = fixtures(half, dir / "planes.h5", dir / "fixtures.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.stderr_text.find("planes.h5"), std::string::npos);
  EXPECT_EQ(testing::read_text(dir / "fixtures.h5"), before);
  // Not a planes file, a missing cloud, fixtures without planes.
  testing::write_text(dir / "junk.h5", "not hdf5");
  EXPECT_EQ(fixtures(cloud, dir / "junk.h5", dir / "f2.h5").exit_code, 2);
  EXPECT_FALSE(fs::exists(dir / "f2.h5"));
  EXPECT_EQ(planes(dir / "missing.pcd", dir / "p2.h5").exit_code, 2);
  const auto no_planes = run({bin("semap-fronts"), "--in", "cloud=" + cloud.string(), "--in", "fixtures=" + (dir / "fixtures.h5").string(),
                              "--out", "hypotheses=" + (dir / "h.h5").string()});
  EXPECT_EQ(no_planes.exit_code, 2);
  EXPECT_EQ(testing::count_lines(no_planes.stderr_text.substr(no_planes.stderr_text.rfind("error"))), 1u);
  EXPECT_EQ(run({bin("semap-fixtures"), "--in", "cloud=" + cloud.string(), "--in", "planes=" + (dir / "planes.h5").string(), "--set",
                 "max_distance=0.01", "--out", "fixtures=" + (dir / "f3.h5").string()})
                .exit_code,
            2);
  // The images without the poses that place them.
  const auto no_poses =
      run({bin("semap-fixtures"), "--in", "cloud=" + cloud.string(), "--in", "planes=" + (dir / "planes.h5").string(),
           "--in", "dataset=" + dir.string(), "--out", "fixtures=" + (dir / "f4.h5").string()});
  EXPECT_EQ(no_poses.exit_code, 2);
  EXPECT_NE(no_poses.stderr_text.find("poses"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "f4.h5"));
}

TEST_F(InterpretationE2E, PclsPlaneTestCloudGivesThePlanePclsTestExpects) {
  const auto file = testing::mirror_file("PointCloudLibrary/pcl/1fdb03883eab28f642e938d9bf4d317903212cb4/test/sac_plane_test.pcd");
  if (file.empty()) GTEST_SKIP() << "real-data mirror not found";
  const auto p = planes(file, dir / "planes.h5");
  ASSERT_EQ(p.exit_code, 0) << p.stderr_text;
  const auto set = planes::read_plane_set(dir / "planes.h5");
  ASSERT_FALSE(set.planes.empty());
  const Eigen::Vector4d c = set.planes[0].coefficients;  // the largest
  // PCL's test_sample_consensus expects a/d, b/d, c/d = -0.8964, -0.5868, -1.208 (within 0.1).
  EXPECT_NEAR(c[0] / c[3], -0.8964, 0.01);
  EXPECT_NEAR(c[1] / c[3], -0.5868, 0.01);
  EXPECT_NEAR(c[2] / c[3], -1.208, 0.03);
  EXPECT_GE(set.planes[0].inliers.size(), 2000u);  // PCL's test asks for 2000 inliers
}

TEST_F(InterpretationE2E, PclsColourSceneFallsIntoCoherentColourRegions) {
  const auto file = testing::mirror_file("PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/tutorials/region_growing_rgb_tutorial.pcd");
  if (file.empty()) GTEST_SKIP() << "real-data mirror not found";
  const auto r = run({bin("semap-fronts"), "--in", "cloud=" + file.string(), "--set", "grow_radius=0.01", "--set", "seed_radius=0.005",
                      "--out", "regions=" + (dir / "regions.pcd").string()});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  const PointCloud regions = read_pcd(dir / "regions.pcd");
  ASSERT_EQ(regions.labels.size(), 307200u);
  std::map<std::uint32_t, std::size_t> sizes;
  for (auto l : regions.labels)
    if (l) ++sizes[l];
  // Measured: 149 regions of at least 100 points over 190 132 of the 259 847 finite points.
  EXPECT_GT(sizes.size(), 20u);
  EXPECT_LT(sizes.size(), 1000u);
  std::size_t covered = 0, largest = 0;
  for (const auto& [l, n] : sizes) covered += n, largest = std::max(largest, n);
  EXPECT_GT(covered, 259847u / 2);
  EXPECT_LT(largest, 259847u / 2);  // colour, not one flood over the scene
  // Each region is of one colour: the grey levels of its points scatter little.
  std::map<std::uint32_t, std::vector<double>> grey;
  for (std::size_t i = 0; i < regions.size(); ++i)
    if (regions.labels[i]) {
      const auto c = regions.rgb[i];
      grey[regions.labels[i]].push_back(0.299 * ((c >> 16) & 255) + 0.587 * ((c >> 8) & 255) + 0.114 * (c & 255));
    }
  // Measured: the median region's MAD is 2.1 grey levels, the 90th percentile 3.0; a few regions
  // seeded across a colour edge keep a wide model (the largest MAD is 25).
  std::vector<double> mads;
  for (auto& [l, values] : grey) mads.push_back(median_and_mad(values).mad);
  std::sort(mads.begin(), mads.end());
  EXPECT_LE(mads[mads.size() / 2], 4.0);
  EXPECT_LE(mads[mads.size() * 9 / 10], 8.0);
}

}  // namespace
}  // namespace semap
