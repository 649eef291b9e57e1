// The whole small job (tests/pipelines/small_map.toml: simulate to map, export, query and every
// evaluation) as a user relies on it: run twice with the same seed and threads, every artifact
// byte-identical; at one thread the evaluations agree within stated tolerances; killed with
// SIGKILL at random points again and again, the next run completes and its artifacts equal the
// uninterrupted run's, with no temporary file left anywhere.
#include <gtest/gtest.h>
#include <signal.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <map>
#include <random>
#include <thread>

#include "semap/common/hash.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using testing::bin;

fs::path pipeline() { return testing::source_dir() / "tests/pipelines/small_map.toml"; }

std::vector<std::string> job(const fs::path& out, int threads) {
  return {bin("semap-run").string(), pipeline().string(), "--out", out.string(), "--threads", std::to_string(threads)};
}

// Every output of every step: path -> SHA-256 (the manifest's; a folder's is over its files).
std::map<std::string, std::string> outputs(const fs::path& run) {
  const auto manifest = nlohmann::json::parse(testing::read_text(run / "manifest.json"));
  std::map<std::string, std::string> out;
  for (const auto& step : manifest.at("steps"))
    for (const auto& [name, o] : step.at("outputs").items()) out[o.at("path").get<std::string>()] = o.at("sha256").get<std::string>();
  return out;
}

// The uninterrupted run at two threads, shared by the tests of this file.
const fs::path& reference() {
  static const fs::path dir = [] {
    const fs::path d = testing::process_run_dir("small_job_reference");
    const auto r = testing::run(job(d, 2));
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    return d;
  }();
  return dir;
}

// Numbers of two metrics documents within `relative` (or 1e-9 absolute); strings equal.
void expect_close(const nlohmann::json& a, const nlohmann::json& b, double relative, const std::string& where) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_LE(std::abs(x - y), 1e-9 + relative * std::max(std::abs(x), std::abs(y))) << where << ": " << x << " vs " << y;
  } else if (a.is_object() && b.is_object()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (const auto& [key, value] : a.items()) expect_close(value, b.at(key), relative, where + "." + key);
  } else if (a.is_array() && b.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (std::size_t i = 0; i < a.size(); ++i) expect_close(a[i], b[i], relative, where + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

void expect_no_temporary_files(const fs::path& run) {
  for (const auto& entry : fs::recursive_directory_iterator(run))
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
}

class WholeJob : public testing::TempDirTest {};

TEST_F(WholeJob, IsByteIdenticalRunToRunAndAgreesWithinTolerancesAtOneThread) {
  const auto expected = outputs(reference());
  ASSERT_GT(expected.size(), 30u);
  ASSERT_EQ(testing::run(job(dir / "again", 2)).exit_code, 0);
  EXPECT_EQ(outputs(dir / "again"), expected);

  const auto one = testing::run(job(dir / "one_thread", 1));
  ASSERT_EQ(one.exit_code, 0) << one.stderr_text;
  // Every evaluation's metrics: the same findings within 1 % (parallel sums and RANSAC streams
  // per thread may move the last digits; counts and names must not change much either).
  std::size_t compared = 0;
  for (const auto& [path, hash] : expected) {
    if (fs::path(path).extension() != ".json" || path.find("evaluation") == std::string::npos) continue;
    SCOPED_TRACE(path);
    expect_close(nlohmann::json::parse(testing::read_text(reference() / path)), nlohmann::json::parse(testing::read_text(dir / "one_thread" / path)),
                 0.01, path);
    ++compared;
  }
  EXPECT_GE(compared, 5u);
}

TEST_F(WholeJob, KilledAtRandomPointsResumesToTheUninterruptedArtifacts) {
  const auto expected = outputs(reference());
  // Kill points as fractions of the uninterrupted job's time on this machine, so a faster or
  // slower machine still kills part-way; seeded, the same fractions on every run of the test.
  // Five kills of at most a fifth each cannot together outrun the job (a killed step restarts).
  double job_seconds = 0;
  const auto manifest = nlohmann::json::parse(testing::read_text(reference() / "manifest.json"));  // kept: the loop reads into it
  for (const auto& step : manifest.at("steps")) job_seconds += step.at("wall_seconds").get<double>();
  std::mt19937 random(20261216);
  std::uniform_real_distribution<double> fraction(0.03, 0.2);
  int killed = 0;
  for (int attempt = 0; attempt < 5; ++attempt) {
    ProcessOptions options;
    options.capture_output = true;
    ChildProcess child(job(dir / "resumed", 2), options);
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(1000 * job_seconds * fraction(random))));
    child.kill(SIGKILL);  // the runner's stages die with it (PR_SET_PDEATHSIG)
    killed += child.wait().signal == SIGKILL;
  }
  EXPECT_GE(killed, 4);
  const auto r = testing::run(job(dir / "resumed", 2));
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(outputs(dir / "resumed"), expected);
  expect_no_temporary_files(dir / "resumed");
}

// Each long step on its own: its command (the manifest's) killed with SIGKILL at a seeded random
// point of its run (5 to 60 % of its time), for every step that takes 0.3 s or more; each time the step's outputs
// are still the uninterrupted run's, and the runner's next run, forced through every killed step,
// ends with every artifact equal to the uninterrupted run's and no temporary file anywhere.
TEST_F(WholeJob, EachLongStepKilledPartWayLeavesItsOutputsAndTheNextRunResumes) {
  const auto expected = outputs(reference());
  const fs::path run_dir = dir / "steps_killed";
  fs::copy(reference(), run_dir, fs::copy_options::recursive);
  const auto manifest = nlohmann::json::parse(testing::read_text(reference() / "manifest.json"));
  std::mt19937 random(20261217);
  std::uniform_real_distribution<double> fraction(0.05, 0.6);
  std::vector<std::string> forced;
  int killed = 0, long_steps = 0;
  for (const auto& step : manifest.at("steps")) {
    const double seconds = step.value("wall_seconds", 0.0);
    if (step.value("status", "") != "ran" || seconds < 0.3) continue;
    const std::string name = step.at("name").get<std::string>();
    SCOPED_TRACE(name);
    ++long_steps;
    ProcessOptions options;
    options.capture_output = true;
    options.working_directory = run_dir;
    ChildProcess child({"/bin/sh", "-c", "exec " + step.at("command").get<std::string>()}, options);
    std::this_thread::sleep_for(std::chrono::duration<double>(fraction(random) * seconds));
    child.kill(SIGKILL);
    const bool was_running = child.wait().signal == SIGKILL;
    killed += was_running;
    if (was_running) forced.push_back(name);
    // Killed or finished first, its outputs are the uninterrupted run's (a finished run made the
    // same bytes; a killed one committed nothing).
    for (const auto& [port, o] : step.at("outputs").items())
      EXPECT_EQ(content_hash(run_dir / o.at("path").get<std::string>()), o.at("sha256").get<std::string>()) << name << " " << port;
  }
  EXPECT_GE(long_steps, 5);  // simulate, colorize, preprocess, register, interact at least
  EXPECT_GE(2 * killed, long_steps) << "too few steps were still running when killed";
  std::vector<std::string> argv = job(run_dir, 2);
  argv.push_back("--force");
  argv.insert(argv.end(), forced.begin(), forced.end());
  const auto r = testing::run(argv);
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  for (const auto& name : forced) EXPECT_NE(r.stderr_text.find(name), std::string::npos);
  EXPECT_EQ(outputs(run_dir), expected);
  expect_no_temporary_files(run_dir);
}

}  // namespace
}  // namespace semap
