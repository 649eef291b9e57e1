// Pipeline files: ordering by data flow, and errors that name the file.
#include <gtest/gtest.h>

#include "pipeline.hpp"
#include "semap/common/error.hpp"
#include "test_support.hpp"

namespace semap::runner {
namespace {

class PipelineTest : public testing::TempDirTest {
 protected:
  std::string error_of(const std::string& text) {
    testing::write_text(dir / "p.toml", text);
    try {
      load_pipeline(dir / "p.toml", {});
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(PipelineTest, OrdersStepsByTheirInputsAndFindsUpstream) {
  testing::write_text(dir / "p.toml",
                      "[[steps]]\nname = \"b\"\nstage = \"preprocess\"\nin = { cloud = \"a/x.pcd\" }\nout = { cloud = \"b/y.pcd\" }\n"
                      "[[steps]]\nname = \"a\"\nstage = \"generate-cloud\"\nout = { cloud = \"a/x.pcd\" }\n"
                      "[[steps]]\nname = \"c\"\nstage = \"generate-cloud\"\nout = { cloud = \"c/z.pcd\" }\n");
  const Pipeline p = load_pipeline(dir / "p.toml", {});
  ASSERT_EQ(p.steps.size(), 3u);
  EXPECT_EQ(p.steps[0].name, "a");
  EXPECT_EQ(p.steps[1].name, "b");
  EXPECT_EQ(p.steps[2].name, "c");
  EXPECT_EQ(upstream_of(p, "b"), (std::vector<bool>{true, true, false}));
}

// Every pipeline that ships loads, and every stage it names is built (a renamed stage or a typo
// in a pipeline file is caught here, not by a user).
TEST_F(PipelineTest, EveryShippedPipelineLoadsAndNamesBuiltStages) {
  int pipelines = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::source_dir() / "pipelines")) {
    if (entry.path().extension() != ".toml") continue;
    ++pipelines;
    const Pipeline p = load_pipeline(entry.path(), {dir / "dataset"});
    EXPECT_FALSE(p.steps.empty()) << entry.path();
    for (const auto& step : p.steps) EXPECT_TRUE(std::filesystem::exists(testing::bin("semap-" + step.stage))) << entry.path() << ": " << step.stage;
  }
  EXPECT_GE(pipelines, 10);
}

TEST_F(PipelineTest, ErrorsNameTheFileAndTheProblem) {
  EXPECT_NE(error_of("[[steps]]\nstage = \"x\"\nout = { a = \"1\" }\nouts = 3\n").find("unknown key 'outs'"), std::string::npos);
  EXPECT_NE(error_of("[[steps]]\nstage = \"x\"\n").find("has no outputs"), std::string::npos);
  EXPECT_NE(error_of("[[steps]]\nstage = \"x\"\nout = { a = \"1\" }\n[[steps]]\nstage = \"x\"\nout = { a = \"2\" }\n").find("two steps are named x"),
            std::string::npos);
  EXPECT_NE(error_of("[[steps]]\nname = \"a\"\nstage = \"x\"\nout = { a = \"1\" }\n[[steps]]\nname = \"b\"\nstage = \"x\"\nout = { a = \"1\" }\n")
                .find("made by two steps"),
            std::string::npos);
  const std::string cycle = error_of(
      "[[steps]]\nname = \"a\"\nstage = \"x\"\nin = { i = \"2\" }\nout = { o = \"1\" }\n"
      "[[steps]]\nname = \"b\"\nstage = \"x\"\nin = { i = \"1\" }\nout = { o = \"2\" }\n");
  EXPECT_NE(cycle.find("cycle: a, b"), std::string::npos) << cycle;
  EXPECT_NE(cycle.find("p.toml"), std::string::npos) << cycle;
  EXPECT_NE(error_of("[[steps]]\nstage = \"x\"\nout = { a = \"{dataset}/x\" }\n").find("no --dataset"), std::string::npos);
}

}  // namespace
}  // namespace semap::runner
