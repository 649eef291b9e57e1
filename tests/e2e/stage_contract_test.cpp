// The stage contract as a user meets it: --help, exit codes, one-line errors that name the
// file, earlier outputs untouched on failure, byte-identical artifacts for equal runs.
#include <gtest/gtest.h>

#include "semap/common/hdf5.hpp"
#include "semap/common/provenance.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

using testing::bin;
using testing::read_text;
using testing::run;
using testing::write_text;

class StageContract : public testing::TempDirTest {
 protected:
  // A small generated scan at dir/scan.pcd (and its truth).
  void generate(const std::string& name = "scan", std::uint64_t seed = 1, int threads = 2) {
    const auto r = run({bin("semap-generate-cloud"), "--set", "points=5000", "--out", "cloud=" + (dir / (name + ".pcd")).string(),
                        "--out", "truth=" + (dir / (name + ".h5")).string(), "--seed", std::to_string(seed), "--threads",
                        std::to_string(threads)});
    ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  }
  ProcessResult preprocess(const std::vector<std::string>& extra, const std::string& in = "scan.pcd", const std::string& out = "out.pcd") {
    std::vector<std::string> argv = {bin("semap-preprocess"), "--in", "cloud=" + (dir / in).string(), "--out", "cloud=" + (dir / out).string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run(argv);
  }
  // Exit code 2 with exactly one line on stderr that contains every `needle`.
  void expect_bad_input(const ProcessResult& r, const std::vector<std::string>& needles) {
    EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
    EXPECT_EQ(testing::count_lines(r.stderr_text), 1u) << r.stderr_text;
    for (const auto& n : needles) EXPECT_NE(r.stderr_text.find(n), std::string::npos) << "'" << n << "' not in: " << r.stderr_text;
  }
};

TEST_F(StageContract, HelpListsInputsOutputsAndParametersWithDefaultsAndUnits) {
  const auto r = run({bin("semap-preprocess"), "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* text : {"--in cloud=PATH", "--out cloud=PATH", "preprocessed_scan", "outlier_mean_k", "= 20", "points",
                           "normal_radius", "= 0.05", " m ", "[one of: knn radius]", "--threads"})
    EXPECT_NE(r.stdout_text.find(text), std::string::npos) << text;
}

TEST_F(StageContract, ConfigErrorsExitTwoNamingKeyAndFile) {
  generate();
  const auto config = dir / "bad.toml";
  write_text(config, "[preprocess]\nnormal_k = 10\nnormal_kk = 12\n");
  expect_bad_input(preprocess({"--config", config.string()}), {config.string(), "preprocess.normal_kk", "line 3"});
  write_text(config, "[preprocess]\nnormal_k = \"ten\"\n");
  expect_bad_input(preprocess({"--config", config.string()}), {config.string(), "preprocess.normal_k must be an integer"});
  write_text(config, "[preprocess]\nnormal_k = 10\nnormal_k = 12\n");
  expect_bad_input(preprocess({"--config", config.string()}), {config.string(), "normal_k"});
  expect_bad_input(preprocess({"--set", "preprocess.normal_k=1"}), {"--set", "preprocess.normal_k = 1 is below the minimum 3"});
  expect_bad_input(preprocess({"--config", (dir / "none.toml").string()}), {"none.toml", "config file not found"});
  EXPECT_FALSE(std::filesystem::exists(dir / "out.pcd"));
}

TEST_F(StageContract, CommandLineErrorsExitTwo) {
  generate();
  expect_bad_input(run({bin("semap-preprocess"), "--out", "cloud=" + (dir / "o.pcd").string()}), {"give exactly one of cloud=FILE and clouds=DIR"});
  expect_bad_input(preprocess({"--in", "extra=x"}), {"no input 'extra'"});
  expect_bad_input(preprocess({}, "missing.pcd"), {"missing.pcd", "input file not found"});
  expect_bad_input(preprocess({}, "scan.pcd", "scan.pcd"), {"is both input cloud and an output"});
  expect_bad_input(preprocess({"--threads", "many"}), {"command line"});
}

TEST_F(StageContract, CorruptOrTruncatedPcdExitsTwoAndLeavesTheEarlierOutputUntouched) {
  generate();
  ASSERT_EQ(preprocess({}).exit_code, 0);
  const std::string before = read_text(dir / "out.pcd");
  const std::string sidecar = read_text(dir / "out.pcd.provenance.toml");
  const std::string scan = read_text(dir / "scan.pcd");
  write_text(dir / "truncated.pcd", scan.substr(0, scan.size() / 2));
  expect_bad_input(preprocess({}, "truncated.pcd"), {(dir / "truncated.pcd").string(), "truncated"});
  write_text(dir / "garbage.pcd", "\x89PNG\r\n\x1a\n garbage");
  expect_bad_input(preprocess({}, "garbage.pcd"), {(dir / "garbage.pcd").string(), "not a PCD file"});
  EXPECT_EQ(read_text(dir / "out.pcd"), before);
  EXPECT_EQ(read_text(dir / "out.pcd.provenance.toml"), sidecar);
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
}

TEST_F(StageContract, Hdf5WithAMissingDatasetExitsTwo) {
  generate();
  ASSERT_EQ(run({bin("semap-inspect"), (dir / "scan.h5").string()}).exit_code, 0);
  {
    // The same artifact without its /normals dataset.
    H5File f = H5File::create(dir / "broken.h5");
    f.write<std::uint32_t>("/labels", {1, 2, 3}, {3});
    Provenance p;
    p.artifact_type = "cloud_truth";
    write_provenance(f, p);
    f.close();
  }
  expect_bad_input(run({bin("semap-inspect"), (dir / "broken.h5").string()}), {(dir / "broken.h5").string(), "missing dataset /normals"});
  const std::string bytes = read_text(dir / "scan.h5");
  write_text(dir / "cut.h5", bytes.substr(0, bytes.size() / 3));
  expect_bad_input(run({bin("semap-inspect"), (dir / "cut.h5").string()}), {(dir / "cut.h5").string()});
}

TEST_F(StageContract, SameSeedAndThreadsGiveByteIdenticalArtifacts) {
  generate("a", 7);
  generate("b", 7);
  generate("c", 8);
  EXPECT_EQ(read_text(dir / "a.pcd"), read_text(dir / "b.pcd"));
  EXPECT_EQ(read_text(dir / "a.h5"), read_text(dir / "b.h5"));
  EXPECT_NE(read_text(dir / "a.pcd"), read_text(dir / "c.pcd"));
  ASSERT_EQ(preprocess({"--threads", "2"}, "a.pcd", "pa.pcd").exit_code, 0);
  ASSERT_EQ(preprocess({"--threads", "2"}, "a.pcd", "pb.pcd").exit_code, 0);
  ASSERT_EQ(preprocess({"--threads", "1"}, "a.pcd", "p1.pcd").exit_code, 0);
  EXPECT_EQ(read_text(dir / "pa.pcd"), read_text(dir / "pb.pcd"));
  // Provenance differs only where the output path and thread count do; the cloud not at all.
  EXPECT_EQ(read_text(dir / "pa.pcd"), read_text(dir / "p1.pcd"));
  EXPECT_EQ(read_text(dir / "pa.pcd.provenance.toml"), read_text(dir / "pb.pcd.provenance.toml"));
}

TEST_F(StageContract, ProvenanceRecordsConfigInputsSeedAndThreads) {
  generate();
  ASSERT_EQ(preprocess({"--set", "normal_k=12", "--threads", "1", "--seed", "5"}).exit_code, 0);
  const auto p = read_provenance(dir / "out.pcd");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->artifact_type, "preprocessed_scan");
  EXPECT_EQ(p->stage, "preprocess");
  EXPECT_NE(p->config.find("normal_k = 12"), std::string::npos);
  EXPECT_EQ(p->seed, 5u);
  EXPECT_EQ(p->threads, 1);
  ASSERT_EQ(p->inputs.size(), 1u);
  EXPECT_EQ(p->inputs[0].name, "cloud");
  EXPECT_EQ(p->inputs[0].path, (dir / "scan.pcd").string());
  EXPECT_EQ(read_text(dir / "out.pcd.provenance.toml").find("time"), std::string::npos);  // no clock in artifacts
}

}  // namespace
}  // namespace semap
