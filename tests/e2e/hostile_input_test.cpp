// What a hostile user does to the stages and the runner beyond bad files (the bad-input
// corpus): outputs that would destroy a user's files, two runners in one folder, edited
// artifacts, disks that are full or read-only, signals, quotes in paths, corrupt manifests
// (docs/hardening.md). Each case is a user's mistake: exit code 2, one line naming the user's
// path, nothing of the user's changed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "test_support.hpp"

namespace semap {
namespace {

namespace fs = std::filesystem;
using testing::bin;
using testing::count_lines;
using testing::read_text;
using testing::run;
using testing::write_text;

class HostileInput : public testing::TempDirTest {
 protected:
  // A small valid cloud, written by semap-generate-cloud.
  fs::path cloud(const fs::path& path) {
    fs::create_directories(path.parent_path());
    const auto r =
        run({bin("semap-generate-cloud"), "--set", "generate_cloud.points=2000", "--out", "cloud=" + path.string()});
    EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
    return path;
  }
  // Every file below `folder` with its bytes, to compare before and after a refused run.
  static std::map<std::string, std::string> snapshot(const fs::path& folder) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(folder))
      if (e.is_regular_file()) files[e.path().lexically_relative(folder).string()] = read_text(e.path());
    return files;
  }
  static void expect_refused(const ProcessResult& r, const std::string& named) {
    EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
    EXPECT_EQ(count_lines(r.stderr_text), 1u) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find(named), std::string::npos) << r.stderr_text;
  }
  void write_pipeline(const fs::path& file) {
    write_text(
        file,
        "[pipeline]\nname = \"t\"\n"
        "[[steps]]\nname = \"generate\"\nstage = \"generate-cloud\"\nseed = 1\nset = [\"generate_cloud.points=3000\"]\n"
        "out = { cloud = \"scan/cloud.pcd\", truth = \"scan/truth.h5\" }\n"
        "[[steps]]\nname = \"preprocess\"\nstage = \"preprocess\"\nin = { cloud = \"scan/cloud.pcd\" }\n"
        "out = { cloud = \"pre/cloud.pcd\" }\n");
  }
};

TEST_F(HostileInput, AnOutputFolderThatHoldsAnInputOrFilesSemapDidNotWriteIsRefusedUntouched) {
  const fs::path x = dir / "x";
  cloud(x / "in" / "scan_000.pcd");
  write_text(x / "notes.txt", "the user's own notes");
  const auto before = snapshot(x);
  expect_refused(
      run({bin("semap-preprocess"), "--in", "clouds=" + (x / "in").string(), "--out", "clouds=" + x.string()}),
      x.string());
  EXPECT_EQ(snapshot(x), before);

  // No input inside, but a file of the user's: refused too.
  const fs::path y = dir / "y";
  write_text(y / ".hidden_notes", "kept");
  expect_refused(
      run({bin("semap-preprocess"), "--in", "clouds=" + (x / "in").string(), "--out", "clouds=" + y.string()}),
      ".hidden_notes");
  EXPECT_EQ(read_text(y / ".hidden_notes"), "kept");

  // A folder semap wrote is replaced; once a stray file is put in it, it is not.
  const fs::path z = dir / "z";
  const std::vector<std::string> preprocess = {bin("semap-preprocess"), "--in", "clouds=" + (x / "in").string(),
                                               "--out", "clouds=" + z.string()};
  ASSERT_EQ(run(preprocess).exit_code, 0);
  auto again = preprocess;
  again.insert(again.end(), {"--set", "preprocess.normal_k=12"});
  ASSERT_EQ(run(again).exit_code, 0) << "a stage replaces the folder it wrote";
  write_text(z / "sub" / "mine.txt", "mine");
  expect_refused(run(preprocess), "sub/mine.txt");
  EXPECT_EQ(read_text(z / "sub" / "mine.txt"), "mine");
}

TEST_F(HostileInput, AnOutputThatIsADeviceAFifoOrAFolderIsRefusedAndNoSidecarAppears) {
  const fs::path in = cloud(dir / "in.pcd");
  const fs::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  expect_refused(run({bin("semap-preprocess"), "--in", "cloud=" + in.string(), "--out", "cloud=" + fifo.string()}),
                 fifo.string());
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_FALSE(fs::exists(fifo.string() + ".provenance.toml"));
  // ... and as an input it is not read (it would block for ever).
  expect_refused(
      run({bin("semap-preprocess"), "--in", "cloud=" + fifo.string(), "--out", "cloud=" + (dir / "o.pcd").string()}),
      "FIFO");
  // A link to a device is the device (as /dev/full would be).
  fs::create_symlink("/dev/null", dir / "null_link");
  expect_refused(
      run({bin("semap-preprocess"), "--in", "cloud=" + in.string(), "--out", "cloud=" + (dir / "null_link").string()}),
      "null_link");
  EXPECT_TRUE(fs::is_symlink(dir / "null_link"));
  fs::create_directories(dir / "a_folder");
  expect_refused(
      run({bin("semap-preprocess"), "--in", "cloud=" + in.string(), "--out", "cloud=" + (dir / "a_folder").string()}),
      "a_folder");
  // A folder output where a file stands.
  write_text(dir / "a_file", "x");
  expect_refused(
      run({bin("semap-preprocess"), "--in", "clouds=" + dir.string(), "--out", "clouds=" + (dir / "a_file").string()}),
      "a_file");
  EXPECT_EQ(read_text(dir / "a_file"), "x");
  // An output whose parent is a file.
  expect_refused(run({bin("semap-preprocess"), "--in", "cloud=" + in.string(), "--out",
                      "cloud=" + (dir / "a_file" / "out.pcd").string()}),
                 "not a folder");
}

TEST_F(HostileInput, ASecondRunnerInALockedRunFolderSaysWhoHoldsItAndStops) {
  write_pipeline(dir / "p.toml");
  fs::create_directories(dir / "out");
  // Another runner's lock, held by this test (the runner's own lock file and flock).
  const int fd = ::open((dir / "out" / ".semap-run.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  const std::string holder = "pid 4242, pipeline other\n";
  ASSERT_EQ(::write(fd, holder.data(), holder.size()), ssize_t(holder.size()));
  const std::vector<std::string> runner = {
      bin("semap-run"), (dir / "p.toml").string(), "--out", (dir / "out").string(), "--threads", "2"};
  const auto refused = run(runner);
  expect_refused(refused, "pid 4242");
  EXPECT_FALSE(fs::exists(dir / "out" / "manifest.json"));
  ::close(fd);  // released as a dead runner's is
  const auto r = run(runner);
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
}

TEST_F(HostileInput, AnEditedHdf5OutputIsOutOfDateAsAnEditedPcdIs) {
  const std::vector<std::string> stage = {
      bin("semap-generate-cloud"),         "--set", "generate_cloud.points=2000",      "--out",
      "cloud=" + (dir / "c.pcd").string(), "--out", "truth=" + (dir / "t.h5").string()};
  ASSERT_EQ(run(stage).exit_code, 0);
  auto status = stage;
  status.push_back("--status");
  auto up_to_date = [&] { return nlohmann::json::parse(run(status).stdout_text).at("up_to_date").get<bool>(); };
  ASSERT_TRUE(up_to_date());
  {
    std::fstream f(dir / "t.h5", std::ios::in | std::ios::out | std::ios::binary | std::ios::ate);
    f << "appended by hand";  // HDF5 still opens it; the bytes differ
  }
  EXPECT_FALSE(up_to_date());
  ASSERT_EQ(run(stage).exit_code, 0);
  EXPECT_TRUE(up_to_date());
}

TEST_F(HostileInput, SeedsOutsideZeroToTwoToTheSixtyFourAreRefusedOnEveryCommandLine) {
  const fs::path in = cloud(dir / "in.pcd");
  write_pipeline(dir / "p.toml");
  for (const std::string seed : {"-1", "18446744073709551616", "1e3"}) {
    SCOPED_TRACE(seed);
    expect_refused(run({bin("semap-preprocess"), "--in", "cloud=" + in.string(), "--out",
                        "cloud=" + (dir / "o.pcd").string(), "--seed", seed}),
                   "--seed");
    expect_refused(run({bin("semap-run"), (dir / "p.toml").string(), "--out", (dir / "run").string(), "--seed", seed}),
                   "--seed");
  }
  EXPECT_FALSE(fs::exists(dir / "o.pcd"));
  EXPECT_EQ(run({bin("semap-preprocess"), "--in", "cloud=" + in.string(), "--out", "cloud=" + (dir / "o.pcd").string(),
                 "--seed", "18446744073709551615"})
                .exit_code,
            0);
}

TEST_F(HostileInput, AnIntegerTooLargeIsReportedAsTypedAndATinyVoxelAsBelowItsPhysicalBound) {
  const fs::path in = cloud(dir / "in.pcd");
  const auto big = run({bin("semap-preprocess"), "--set", "preprocess.normal_k=9223372036854775807", "--in",
                        "cloud=" + in.string(), "--out", "cloud=" + (dir / "o.pcd").string()});
  expect_refused(big, "9223372036854775807 is above the maximum");
  const auto tiny = run({bin("semap-preprocess"), "--set", "preprocess.voxel_size=1e-30", "--in",
                         "cloud=" + in.string(), "--out", "cloud=" + (dir / "o.pcd").string()});
  expect_refused(tiny, "at least 0.001");
  EXPECT_FALSE(fs::exists(dir / "o.pcd"));
}

TEST_F(HostileInput, ACommandWithAQuoteInAPathIsRecordedSoThatAShellReplaysIt) {
  // The pipeline and its config in a folder whose name has a quote and a space: the step's
  // command names the config by its absolute path.
  const fs::path folder = dir / "it's here";
  write_pipeline(folder / "p.toml");
  write_text(folder / "c.toml", "[preprocess]\nnormal_k = 15\n");
  std::string pipeline = read_text(folder / "p.toml");
  pipeline.replace(pipeline.find("name = \"t\"\n"), 11, "name = \"t\"\nconfig = \"c.toml\"\n");
  write_text(folder / "p.toml", pipeline);
  const fs::path out = dir / "run";
  ASSERT_EQ(run({bin("semap-run"), (folder / "p.toml").string(), "--out", out.string(), "--threads", "1"}).exit_code,
            0);
  const auto manifest = nlohmann::json::parse(read_text(out / "manifest.json"));
  const std::string command = manifest.at("steps").at(1).at("command");
  ASSERT_NE(command.find("it"), std::string::npos) << command;
  fs::remove(out / "pre" / "cloud.pcd");
  const auto replay = run({"/bin/sh", "-c", command}, out);
  EXPECT_EQ(replay.exit_code, 0) << command << "\n" << replay.stderr_text;
  EXPECT_TRUE(fs::exists(out / "pre" / "cloud.pcd"));
}

TEST_F(HostileInput, ACorruptManifestIsNamedByTheReportAndOnlyCostsTheRunnerItsEarlierTimings) {
  write_pipeline(dir / "p.toml");
  fs::create_directories(dir / "run");
  const std::string corrupt =
      R"({"pipeline": "t", "steps": [{"name": "generate", "status": "ran", "wall_seconds": "slow"}, {"name": 7}]})";
  write_text(dir / "run" / "manifest.json", corrupt);
  expect_refused(run({bin("semap-evaluate"), "--in", "manifest=" + (dir / "run" / "manifest.json").string(), "--out",
                      "report=" + (dir / "r.html").string(), "--out", "metrics=" + (dir / "r.json").string()}),
                 "manifest.json");
  const auto r = run({bin("semap-run"), (dir / "p.toml").string(), "--out", (dir / "run").string(), "--threads", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("timings of earlier runs are dropped"), std::string::npos) << r.stderr_text;
}

// A folder on a file system of its own (a private mount namespace, so nothing outside sees it):
// `setup` runs first in the shell, then the command. Skipped where mounts are not allowed.
ProcessResult in_own_mount(const fs::path& mount, const std::string& options, const std::string& setup,
                           const std::vector<std::string>& argv) {
  std::string command = "mount -t tmpfs -o " + options + " tmpfs '" + mount.string() + "' && " + setup + " exec \"$@\"";
  std::vector<std::string> full = {"unshare", "-m", "/bin/sh", "-c", command, "sh"};
  full.insert(full.end(), argv.begin(), argv.end());
  return run(full);
}

TEST_F(HostileInput, AFullDiskOrAReadOnlyFolderIsSaidInOneLineNamingTheUsersPath) {
  if (run({"unshare", "-m", "/bin/sh", "-c", "mount -t tmpfs tmpfs /mnt"}).exit_code != 0)
    GTEST_SKIP() << "no mount namespaces here";
  const fs::path in = cloud(dir / "in.pcd");
  const fs::path mount = dir / "mnt";
  fs::create_directories(mount);
  const std::vector<std::string> stage = {bin("semap-preprocess"), "--in", "cloud=" + in.string(), "--out",
                                          "cloud=" + (mount / "out.pcd").string()};
  // Full before the stage starts, and full part way (the data fits, its sidecar does not).
  const auto full = in_own_mount(mount, "size=64k",
                                 "dd if=/dev/zero of='" + (mount / "fill").string() + "' bs=4k 2>/dev/null;", stage);
  expect_refused(full, "no space left");
  EXPECT_NE(full.stderr_text.find((mount / "out.pcd").string()), std::string::npos) << full.stderr_text;
  EXPECT_EQ(full.stderr_text.find(".tmp."), std::string::npos) << "names a temporary: " << full.stderr_text;
  const auto part_way = in_own_mount(mount, "size=40k", "", stage);
  EXPECT_EQ(part_way.exit_code, 2) << part_way.stderr_text;
  EXPECT_NE(part_way.stderr_text.find("no space left"), std::string::npos) << part_way.stderr_text;
  EXPECT_NE(part_way.stderr_text.find((mount / "out.pcd").string()), std::string::npos) << part_way.stderr_text;
  const auto read_only = in_own_mount(mount, "ro", "", stage);
  expect_refused(read_only, "read-only");
  EXPECT_NE(read_only.stderr_text.find((mount / "out.pcd").string()), std::string::npos) << read_only.stderr_text;
}

// Runs `argv` until a temporary of its appears below `folder`, then sends `signal_number`.
ProcessResult signalled_once_writing(const std::vector<std::string>& argv, const fs::path& folder, int signal_number) {
  ProcessOptions options;
  options.capture_output = true;
  ChildProcess child(argv, options);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool seen = false;
  while (!seen && child.running() && std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
      seen = seen || it->path().filename().string().find(".tmp.") != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(seen) << "no temporary appeared";
  child.kill(signal_number);
  return child.wait();
}

std::vector<std::string> temporaries_below(const fs::path& folder) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(folder))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(e.path().string());
  return found;
}

TEST_F(HostileInput, TerminationSignalsLeaveNoTemporaryBehindAStageOrTheRunner) {
  const fs::path config = testing::source_dir() / "configs/datasets/kitchen-small.toml";
  for (const int signal_number : {SIGTERM, SIGINT, SIGHUP}) {
    SCOPED_TRACE(signal_number);
    const fs::path out = dir / ("sim_" + std::to_string(signal_number));
    fs::create_directories(out);
    // 20 poses: writing the dataset takes about a second, long enough to be caught at it
    const auto r = signalled_once_writing({bin("semap-simulate"), "--config", config.string(), "--set",
                                           "simulate.scan_poses=20", "--out", "dataset=" + (out / "dataset").string()},
                                          out, signal_number);
    EXPECT_EQ(r.signal, signal_number) << r.stderr_text;
    EXPECT_EQ(temporaries_below(out), std::vector<std::string>{});
    EXPECT_FALSE(fs::exists(out / "dataset"));
  }
  // The runner passes the signal to its stage, which cleans up; then it ends by it too.
  write_text(dir / "sim.toml",
             "[pipeline]\nname = \"s\"\nconfig = \"" + config.string() +
                 "\"\n[[steps]]\nname = \"simulate\"\nstage = \"simulate\"\nset = [\"simulate.scan_poses=20\"]\n"
                 "out = { dataset = \"dataset\" }\n");
  fs::create_directories(dir / "run");
  const auto r = signalled_once_writing(
      {bin("semap-run"), (dir / "sim.toml").string(), "--out", (dir / "run").string()}, dir / "run", SIGTERM);
  EXPECT_EQ(r.signal, SIGTERM) << r.stderr_text;
  EXPECT_EQ(temporaries_below(dir / "run"), std::vector<std::string>{});
}

TEST_F(HostileInput, TheRunnerRemovesTemporariesThatDeadProcessesLeftAnywhereInItsRunFolder) {
  write_pipeline(dir / "p.toml");
  // A process that has ended: its pid names the orphans (as after a SIGKILL).
  const auto dead = run({"/bin/sh", "-c", "echo $$"});
  const std::string pid = dead.stdout_text.substr(0, dead.stdout_text.find('\n'));
  write_text(dir / "run" / "deep" / "er" / (".cloud.pcd.tmp." + pid + ".0"), "half written");
  fs::create_directories(dir / "run" / (".dataset.tmp." + pid + ".3") / "scans");
  write_text(dir / "run" / ("." + std::string("kept.tmp.notapid.0")), "not semap's");  // not a temporary's name: kept
  const auto r = run({bin("semap-run"), (dir / "p.toml").string(), "--out", (dir / "run").string(), "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "run" / "deep" / "er" / (".cloud.pcd.tmp." + pid + ".0")));
  EXPECT_FALSE(fs::exists(dir / "run" / (".dataset.tmp." + pid + ".3")));
  EXPECT_TRUE(fs::exists(dir / "run" / ".kept.tmp.notapid.0"));
}

TEST_F(HostileInput, APcdThatLiesAboutItsDecodedSizeIsRefusedWithinTwiceTheFilesMemory) {
  const fs::path valid = cloud(dir / "valid.pcd");
  // 1 million points declared (12 MB), an LZF stream of 200 kB of literal runs: it decodes to
  // 194 kB, within LZF's ratio of what is declared, so only walking it tells.
  std::string stream;
  while (stream.size() < 200000) stream += char(31) + std::string(32, 'a');
  const std::uint32_t sizes[2] = {std::uint32_t(stream.size()), 12000000u};
  const std::string header =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000000\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1000000\nDATA binary_compressed\n";
  write_text(dir / "lying.pcd", header + std::string(reinterpret_cast<const char*>(sizes), 8) + stream);
  const auto base =
      run({bin("semap-preprocess"), "--in", "cloud=" + valid.string(), "--out", "cloud=" + (dir / "o.pcd").string()});
  ASSERT_EQ(base.exit_code, 0);
  const auto lying = run({bin("semap-preprocess"), "--in", "cloud=" + (dir / "lying.pcd").string(), "--out",
                          "cloud=" + (dir / "o2.pcd").string()});
  expect_refused(lying, "lying.pcd");
  const double file_mb = double(fs::file_size(dir / "lying.pcd")) / (1 << 20);
  EXPECT_LT(lying.peak_rss_mb, base.peak_rss_mb + 2 * file_mb + 1) << "allocated what the header claims";
}

TEST_F(HostileInput, ASimulationThatCannotFitInMemoryIsRefusedBeforeItCastsARay) {
  const fs::path config = testing::source_dir() / "configs/datasets/kitchen-small.toml";
  const auto r = run({"/usr/bin/env", "SEMAP_MEMORY_LIMIT=500M", bin("semap-simulate"), "--config", config.string(),
                      "--set", "simulate.laser_lines=10000", "--set", "simulate.laser_beams=100000", "--out",
                      "dataset=" + (dir / "ds").string()});
  expect_refused(r, "needs about");
  EXPECT_LT(r.wall_seconds, 30.0) << "refused only after casting";
  EXPECT_FALSE(fs::exists(dir / "ds"));
}

}  // namespace
}  // namespace semap
