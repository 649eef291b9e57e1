#include "semap/common/memory.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "semap/common/error.hpp"

namespace semap {
namespace {

constexpr std::uint64_t kUnlimited = std::numeric_limits<std::uint64_t>::max();

// "Key:   123 kB" from a /proc file, in bytes; kUnlimited when absent.
std::uint64_t proc_kilobytes(const char* file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, key.size(), key) != 0 || line.size() <= key.size() || line[key.size()] != ':') continue;
    std::istringstream value(line.substr(key.size() + 1));
    std::uint64_t kb = 0;
    if (value >> kb) return kb * 1024;
  }
  return kUnlimited;
}

// One number in a file ("max" or missing: kUnlimited).
std::uint64_t file_number(const std::string& file) {
  std::ifstream in(file);
  std::string word;
  if (!(in >> word) || word == "max") return kUnlimited;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(word.c_str(), &end, 10);
  return end && *end == '\0' ? std::uint64_t(v) : kUnlimited;
}

// This process's cgroup (v2: one line "0::/path").
std::uint64_t cgroup_headroom() {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("0::", 0) != 0) continue;
    const std::string dir = "/sys/fs/cgroup" + line.substr(3);
    const std::uint64_t max = file_number(dir + "/memory.max"), current = file_number(dir + "/memory.current");
    if (max == kUnlimited) return kUnlimited;
    return current == kUnlimited || current >= max ? 0 : max - current;
  }
  return kUnlimited;
}

std::uint64_t address_space_headroom() {
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return kUnlimited;
  const std::uint64_t used = proc_kilobytes("/proc/self/status", "VmSize");
  if (used == kUnlimited) return kUnlimited;
  return used >= limit.rlim_cur ? 0 : limit.rlim_cur - used;
}

// SEMAP_MEMORY_LIMIT: "2000000000", "512M", "4G".
std::uint64_t environment_limit() {
  const char* text = std::getenv("SEMAP_MEMORY_LIMIT");
  if (!text || !*text) return kUnlimited;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  double scale = 1;
  if (end && (*end == 'K' || *end == 'k')) scale = 1024.0, ++end;
  else if (end && (*end == 'M' || *end == 'm')) scale = 1024.0 * 1024, ++end;
  else if (end && (*end == 'G' || *end == 'g')) scale = 1024.0 * 1024 * 1024, ++end;
  if (!end || *end != '\0' || !(v >= 0)) throw InputError("SEMAP_MEMORY_LIMIT", std::string("is not a size in bytes (K, M or G allowed): ") + text);
  return std::uint64_t(v * scale);
}

}  // namespace

std::uint64_t memory_available() {
  return std::min({proc_kilobytes("/proc/meminfo", "MemAvailable"), cgroup_headroom(), address_space_headroom(), environment_limit()});
}

std::string human_bytes(std::uint64_t bytes) {
  char text[32];
  if (bytes >= (std::uint64_t(1) << 30)) std::snprintf(text, sizeof text, "%.1f GB", double(bytes) / double(1 << 30));
  else std::snprintf(text, sizeof text, "%.0f MB", double(bytes) / double(1 << 20));
  return text;
}

void require_memory(std::uint64_t bytes, const std::string& file, const std::string& what, const std::string& advice) {
  const std::uint64_t available = memory_available();
  if (bytes <= available) return;
  throw InputError(file, what + " needs about " + human_bytes(bytes) + ", " + human_bytes(available) + " are available; " + advice);
}

}  // namespace semap
