#include "test_support.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace semap::testing {
namespace fs = std::filesystem;

fs::path data_mirror() {
  if (const char* env = std::getenv("SEMAP_DATA_MIRROR")) return env;
  const fs::path beside = source_dir().parent_path() / "shared" / "data" / "mirror";
  return fs::exists(beside) ? beside : fs::path();
}

fs::path mirror_file(const std::string& repo_path) {
  const fs::path mirror = data_mirror();
  if (mirror.empty()) return {};
  const fs::path file = mirror / repo_path;
  return fs::exists(file) ? file : fs::path();
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::size_t count_lines(const std::string& text) {
  std::size_t lines = 0;
  for (char c : text) lines += c == '\n';
  if (!text.empty() && text.back() != '\n') ++lines;
  return lines;
}

void TempDirTest::SetUp() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  dir = fs::path(SEMAP_TEST_TMP) / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
}

void TempDirTest::TearDown() {
  if (!HasFailure()) fs::remove_all(dir);
}

ProcessResult run(const std::vector<std::string>& argv, const fs::path& cwd) {
  ProcessOptions options;
  options.capture_output = true;
  if (!cwd.empty()) options.working_directory = cwd;
  return run_process(argv, options);
}

}  // namespace semap::testing
