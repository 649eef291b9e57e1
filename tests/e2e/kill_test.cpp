// SIGKILL in the middle of a stage: no partial output, the previous output intact, and the
// next run completes.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <thread>

#include "test_support.hpp"

namespace semap {
namespace {

using testing::bin;
using testing::read_text;
using testing::run;

class KillTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    // Large enough that preprocessing takes a few seconds on two cores.
    const auto r = run({bin("semap-generate-cloud"), "--set", "points=700000", "--out", "cloud=" + (dir / "scan.pcd").string()});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  }
  std::vector<std::string> preprocess(int normal_k) {
    return {bin("semap-preprocess"), "--in", "cloud=" + (dir / "scan.pcd").string(), "--out", "cloud=" + (dir / "out.pcd").string(),
            "--set", "normal_k=" + std::to_string(normal_k), "--threads", "2"};
  }
  // Starts the command, kills it after `delay`; true if it was still running then.
  bool kill_after(const std::vector<std::string>& argv, std::chrono::milliseconds delay) {
    ProcessOptions options;
    options.capture_output = true;
    ChildProcess child(argv, options);
    std::this_thread::sleep_for(delay);
    child.kill(SIGKILL);
    const auto result = child.wait();
    return result.signal == SIGKILL;
  }
};

TEST_F(KillTest, KilledFirstRunLeavesNoOutput) {
  ASSERT_TRUE(kill_after(preprocess(10), std::chrono::milliseconds(700)));
  EXPECT_FALSE(std::filesystem::exists(dir / "out.pcd"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out.pcd.provenance.toml"));
}

TEST_F(KillTest, KilledRerunLeavesThePreviousOutputIntactAndTheNextRunCompletes) {
  ASSERT_EQ(run(preprocess(10)).exit_code, 0);
  const std::string before = read_text(dir / "out.pcd");
  const std::string sidecar = read_text(dir / "out.pcd.provenance.toml");
  int killed = 0;
  for (int delay_ms : {150, 500, 900}) {
    if (!kill_after(preprocess(15), std::chrono::milliseconds(delay_ms))) continue;  // finished first
    ++killed;
    EXPECT_EQ(read_text(dir / "out.pcd"), before) << "after a kill at " << delay_ms << " ms";
    EXPECT_EQ(read_text(dir / "out.pcd.provenance.toml"), sidecar);
  }
  EXPECT_GE(killed, 2);
  const auto r = run(preprocess(15));
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(read_text(dir / "out.pcd"), before);
  // The killed runs' temporary files were cleaned up by the run that completed.
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
}

// A folder artifact (a dataset) is swapped in whole: a killed simulator leaves the earlier
// dataset exactly as it was, and no half-written folder.
TEST_F(KillTest, KilledSimulatorLeavesTheEarlierDatasetIntact) {
  const auto config = (testing::source_dir() / "configs/datasets/kitchen-small.toml").string();
  auto simulate = [&](int seed) {
    return std::vector<std::string>{bin("semap-simulate"), "--config", config, "--seed", std::to_string(seed), "--out",
                                    "dataset=" + (dir / "ds").string()};
  };
  ASSERT_EQ(run(simulate(1)).exit_code, 0);
  const std::string truth = read_text(dir / "ds/truth.json");
  const std::string provenance = read_text(dir / "ds/provenance.toml");
  int killed = 0;
  for (int delay_ms : {300, 900, 1500}) {
    if (!kill_after(simulate(2), std::chrono::milliseconds(delay_ms))) continue;
    ++killed;
    EXPECT_EQ(read_text(dir / "ds/truth.json"), truth) << delay_ms;
    EXPECT_EQ(read_text(dir / "ds/provenance.toml"), provenance) << delay_ms;
  }
  EXPECT_GE(killed, 2);
  ASSERT_EQ(run(simulate(2)).exit_code, 0);
  EXPECT_NE(read_text(dir / "ds/truth.json"), truth);
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace semap
