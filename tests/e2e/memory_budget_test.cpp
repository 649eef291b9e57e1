// A job that cannot fit is refused before it allocates: exit code 2, one line naming the setting
// that sized it and the memory it needs against what is available, the earlier outputs untouched;
// the same job with room to spare runs. The octree (its resolution) and the next-best-view
// costmaps (their cell and orientations) are the stages whose memory a setting multiplies.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "semap/common/hash.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using testing::bin;

// The small job up to its next best views, shared by this file's tests.
const fs::path& small_run() {
  static const fs::path dir = [] {
    const fs::path d = testing::process_run_dir("memory_budget");
    const auto r = testing::run({bin("semap-run").string(), (testing::source_dir() / "tests/pipelines/small_map.toml").string(), "--out", d.string(),
                                 "--until", "nbv", "--threads", "2"});
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    return d;
  }();
  return dir;
}

// A step's command from the run's manifest, with extra arguments, run in the run's folder under
// `shell_prefix` (an environment variable or a ulimit).
ProcessResult run_step(const std::string& step, const std::string& shell_prefix, const std::string& extra) {
  const auto manifest = nlohmann::json::parse(testing::read_text(small_run() / "manifest.json"));
  for (const auto& s : manifest.at("steps"))
    if (s.at("name") == step)
      return testing::run({"/bin/sh", "-c", shell_prefix + " exec " + s.at("command").get<std::string>() + " " + extra}, small_run());
  ADD_FAILURE() << "no step " << step;
  return {};
}

std::string hash_of(const std::string& relative) { return content_hash(small_run() / relative); }

void expect_refused(const ProcessResult& r, const std::string& setting) {
  EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
  EXPECT_EQ(testing::count_lines(r.stderr_text), 1u) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find(setting + ": "), std::string::npos) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("needs about"), std::string::npos) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("are available"), std::string::npos) << r.stderr_text;
}

TEST(MemoryBudget, AnOctreeTooFineForTheMemoryLimitIsRefusedAndTheEarlierOctreeKept) {
  const std::string before = hash_of("octree/map.ot"), labels = hash_of("octree/labels.h5");
  expect_refused(run_step("octree", "SEMAP_MEMORY_LIMIT=200M", "--set resolution=0.01"), "octree.resolution");
  EXPECT_EQ(hash_of("octree/map.ot"), before);
  EXPECT_EQ(hash_of("octree/labels.h5"), labels);
  // The run's own resolution fits the same limit and gives the same octree.
  const auto fits = run_step("octree", "SEMAP_MEMORY_LIMIT=200M", "");
  EXPECT_EQ(fits.exit_code, 0) << fits.stderr_text;
  EXPECT_EQ(hash_of("octree/map.ot"), before);
}

// The system's own limit, not only semap's variable: an address-space limit (ulimit -v), as a
// batch system sets one. ASan reserves terabytes of address space and cannot start under it.
TEST(MemoryBudget, TheAddressSpaceLimitIsReadAsWhatIsAvailable) {
  if (testing::kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer cannot run under ulimit -v";
  expect_refused(run_step("octree", "ulimit -v 1000000;", "--set resolution=0.01"), "octree.resolution");
}

TEST(MemoryBudget, CostmapsTooFineForTheMemoryLimitAreRefused) {
  const std::string before = hash_of("octree/costmaps.h5");
  expect_refused(run_step("nbv", "SEMAP_MEMORY_LIMIT=20M", "--set cell=0.01 --set orientations=72"), "nbv.cell");
  EXPECT_EQ(hash_of("octree/costmaps.h5"), before);
}

TEST(MemoryBudget, AMalformedLimitIsABadInputNamingTheVariable) {
  const auto r = run_step("octree", "SEMAP_MEMORY_LIMIT=lots", "");
  EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
  EXPECT_EQ(testing::count_lines(r.stderr_text), 1u) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("SEMAP_MEMORY_LIMIT: "), std::string::npos) << r.stderr_text;
}

}  // namespace
}  // namespace semap
