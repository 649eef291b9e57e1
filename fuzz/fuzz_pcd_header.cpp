// The PCD reader's size fields, fuzzed as numbers: the input's first 40 bytes are WIDTH, HEIGHT,
// POINTS, the fields' SIZE and COUNT choices and the binary_compressed size words, written into
// a well-formed header; the rest is the data. Random bytes rarely spell a header whose sizes
// multiply past 64 bits or claim gigabytes; this harness does so on every input. An InputError
// or a cloud, and no allocation over the fuzzer's malloc limit (2 GB), is a pass.
#include <cstring>
#include <string>

#include "fuzz_support.hpp"
#include "semap/common/error.hpp"
#include "semap/common/pcd_io.hpp"

namespace {

template <typename T>
T take(const std::uint8_t*& data, std::size_t& size) {
  T value{};
  const std::size_t n = std::min(sizeof(T), size);
  std::memcpy(&value, data, n);
  data += n;
  size -= n;
  return value;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto width = take<std::uint64_t>(data, size), height = take<std::uint64_t>(data, size),
             points = take<std::uint64_t>(data, size);
  const auto layout = take<std::uint32_t>(data, size);
  const auto compressed = take<std::uint32_t>(data, size), uncompressed = take<std::uint32_t>(data, size);
  static const char* kSizes[] = {"4 4 4", "8 8 8", "4 4 4 4", "1 4 4"};
  static const char* kTypes[] = {"F F F", "F F F", "F F F U", "U F F"};
  static const char* kFields[] = {"x y z", "x y z", "x y z rgb", "x y z"};
  static const char* kData[] = {"ascii", "binary", "binary_compressed"};
  const unsigned kind = layout % 4, encoding = (layout >> 2) % 3;
  const std::uint64_t count = 1 + ((layout >> 4) % 3 == 2 ? (layout >> 8) : 0);
  std::string counts;
  for (int i = 0, n = kind == 2 ? 4 : 3; i < n; ++i) counts += (i ? " " : "") + std::to_string(count);
  std::string pcd = std::string("VERSION 0.7\nFIELDS ") + kFields[kind] + "\nSIZE " + kSizes[kind] + "\nTYPE " +
                    kTypes[kind] + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " +
                    std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA " +
                    kData[encoding] + "\n";
  if (encoding == 2)
    pcd.append(reinterpret_cast<const char*>(&compressed), 4).append(reinterpret_cast<const char*>(&uncompressed), 4);
  pcd.append(reinterpret_cast<const char*>(data), size);
  try {
    const semap::PointCloud cloud =
        semap::read_pcd(semap::fuzz::input_file(reinterpret_cast<const std::uint8_t*>(pcd.data()), pcd.size(), ".pcd"));
    cloud.check_consistent();
  } catch (const semap::InputError&) {
  }
  return 0;
}
