// Config loading: defaults, file values, --set overrides, and errors that name key and file.
#include <gtest/gtest.h>

#include "semap/common/config.hpp"
#include "semap/common/error.hpp"
#include "test_support.hpp"

namespace semap {
namespace {

std::vector<ParamSpec> specs() {
  return {integer_param("mean_k", 20, "points", "neighbours", 1, 100), real_param("radius", 0.05, "m", "radius", 0.001, 1.0),
          bool_param("enabled", true, "switch"), choice_param("mode", "knn", {"knn", "radius"}, "search")};
}

class ConfigTest : public testing::TempDirTest {
 protected:
  std::filesystem::path file(const std::string& text) {
    const auto path = dir / "c.toml";
    testing::write_text(path, text);
    return path;
  }
  // The InputError message of loading `text`, or "" if it loaded.
  std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
      load_config(file(text), "pre", specs(), sets);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(ConfigTest, DefaultsWithoutFile) {
  const Config c = load_config(std::nullopt, "pre", specs(), {});
  EXPECT_EQ(c.integer("mean_k"), 20);
  EXPECT_DOUBLE_EQ(c.real("radius"), 0.05);
  EXPECT_TRUE(c.boolean("enabled"));
  EXPECT_EQ(c.string("mode"), "knn");
}

TEST_F(ConfigTest, FileValuesThenOverrides) {
  const auto path = file("[pre]\nmean_k = 30\nradius = 1\nmode = \"radius\"\n[preprocess]\nnormal_k = 5\n");
  const Config c = load_config(path, "pre", specs(), {"pre.mean_k=40", "enabled=false"});
  EXPECT_EQ(c.integer("mean_k"), 40);
  EXPECT_DOUBLE_EQ(c.real("radius"), 1.0);  // an integer is accepted for a real
  EXPECT_FALSE(c.boolean("enabled"));
  EXPECT_EQ(c.string("mode"), "radius");
}

TEST_F(ConfigTest, SetTakesBareWordsForStrings) {
  const Config c = load_config(std::nullopt, "pre", specs(), {"mode=radius"});
  EXPECT_EQ(c.string("mode"), "radius");
}

TEST_F(ConfigTest, UnknownKeyNamesKeyFileAndLine) {
  const std::string e = error_of("[pre]\nmean_k = 3\nmaen_k = 4\n");
  EXPECT_NE(e.find("c.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("pre.maen_k"), std::string::npos) << e;
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
}

TEST_F(ConfigTest, WrongTypeNamesKey) {
  const std::string e = error_of("[pre]\nmean_k = \"twenty\"\n");
  EXPECT_NE(e.find("pre.mean_k must be an integer"), std::string::npos) << e;
  EXPECT_NE(error_of("[pre]\nmean_k = 2.5\n").find("pre.mean_k must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[pre]\nenabled = 1\n").find("pre.enabled must be true or false"), std::string::npos);
}

TEST_F(ConfigTest, OutOfRangeNamesKeyAndBound) {
  const std::string e = error_of("[pre]\nmean_k = 0\n");
  EXPECT_NE(e.find("pre.mean_k = 0 is below the minimum 1"), std::string::npos) << e;
  EXPECT_NE(error_of("[pre]\nradius = 5.0\n").find("above the maximum"), std::string::npos);
  EXPECT_NE(error_of("[pre]\nmode = \"octree\"\n").find("is not one of: knn, radius"), std::string::npos);
  EXPECT_NE(error_of("[pre]\nradius = nan\n").find("must be finite"), std::string::npos);
}

TEST_F(ConfigTest, DuplicateKeyIsAnErrorNamingTheKey) {
  const std::string e = error_of("[pre]\nmean_k = 3\nmean_k = 4\n");
  EXPECT_NE(e.find("c.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("mean_k"), std::string::npos) << e;
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
}

TEST_F(ConfigTest, UnknownSectionAndStrayKeys) {
  EXPECT_NE(error_of("[prepocess]\nx = 1\n").find("unknown section [prepocess]"), std::string::npos);
  EXPECT_NE(error_of("mean_k = 3\n").find("outside any [section]"), std::string::npos);
}

TEST_F(ConfigTest, SetErrorsNameTheFlag) {
  EXPECT_NE(error_of("", {"pre.nope=1"}).find("--set: unknown key pre.nope"), std::string::npos);
  EXPECT_NE(error_of("", {"other.mean_k=1"}).find("not a parameter of this stage"), std::string::npos);
  EXPECT_NE(error_of("", {"mean_k"}).find("is not key=value"), std::string::npos);
  EXPECT_NE(error_of("", {"mean_k=abc"}).find("pre.mean_k must be an integer"), std::string::npos);
}

TEST_F(ConfigTest, CanonicalTextAndHashFollowTheValues) {
  const Config a = load_config(std::nullopt, "pre", specs(), {});
  const Config b = load_config(std::nullopt, "pre", specs(), {"radius=0.05"});
  const Config c = load_config(std::nullopt, "pre", specs(), {"radius=0.06"});
  EXPECT_EQ(a.canonical_toml(), "[pre]\nmean_k = 20\nradius = 0.05\nenabled = true\nmode = \"knn\"\n");
  EXPECT_EQ(a.hash(), b.hash());
  EXPECT_NE(a.hash(), c.hash());
}

}  // namespace
}  // namespace semap
