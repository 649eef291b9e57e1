#include "test_support.hpp"

#include <unistd.h>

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

namespace {
std::vector<fs::path>& process_run_dirs() {
  static std::vector<fs::path> dirs;
  return dirs;
}
void remove_process_run_dirs() {
  for (const auto& d : process_run_dirs()) {
    std::error_code ignored;
    fs::remove_all(d, ignored);
  }
}
}  // namespace

fs::path process_run_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("semap_" + name + "_" + std::to_string(::getpid()));
  if (process_run_dirs().empty()) std::atexit(remove_process_run_dirs);
  process_run_dirs().push_back(d);
  return d;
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
