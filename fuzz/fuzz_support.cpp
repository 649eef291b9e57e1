#include "fuzz_support.hpp"

#include <unistd.h>

#include <fstream>
#include <string>

namespace semap::fuzz {

const std::filesystem::path& input_file(const std::uint8_t* data, std::size_t size, const char* suffix) {
  static std::filesystem::path path;
  path = std::filesystem::path("/dev/shm") / ("semap-fuzz-" + std::to_string(::getpid()) + suffix);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

}  // namespace semap::fuzz
