#pragma once
// Helpers shared by the test files: a fresh folder per test, running semap's executables,
// reading and writing files.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "semap/common/pcd_io.hpp"
#include "semap/common/subprocess.hpp"

namespace semap::testing {

// Whether this build (tests and stages alike) has AddressSanitizer: it reserves terabytes of
// address space at start, so nothing built with it runs under `ulimit -v`. GCC says so with
// __SANITIZE_ADDRESS__, clang through __has_feature.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

// build/bin, where every semap executable is.
inline std::filesystem::path bin(const std::string& program) { return std::filesystem::path(SEMAP_BIN_DIR) / program; }
inline std::filesystem::path source_dir() { return SEMAP_SOURCE_DIR; }

// The real-data mirror (../shared/data/mirror beside the checkout, or SEMAP_DATA_MIRROR);
// empty when absent, and tests that need it skip.
std::filesystem::path data_mirror();
std::filesystem::path mirror_file(const std::string& repo_path);  // empty if absent

std::string read_text(const std::filesystem::path& path);
void write_text(const std::filesystem::path& path, const std::string& text);
std::size_t count_lines(const std::string& text);

// A folder of this test process for a run shared by a file's tests (`name` and the process id),
// removed when the process exits.
std::filesystem::path process_run_dir(const std::string& name);

// Each test gets its own empty folder, removed when the test passes.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  std::filesystem::path dir;
};

// Test-name spelling of a PCD encoding.
inline std::string format_name(PcdFormat f) {
  return f == PcdFormat::Ascii ? "ascii" : f == PcdFormat::Binary ? "binary" : "binary_compressed";
}

// Runs a command with output captured, in `cwd` when given.
ProcessResult run(const std::vector<std::string>& argv, const std::filesystem::path& cwd = {});

}  // namespace semap::testing
