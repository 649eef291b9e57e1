// The PCD reader on arbitrary bytes: InputError or a cloud, nothing else. Seeds: every PCD of
// tests/corpus and the real-data mirror (docs/hardening.md).
#include "fuzz_support.hpp"
#include "semap/common/error.hpp"
#include "semap/common/pcd_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const semap::PointCloud cloud = semap::read_pcd(semap::fuzz::input_file(data, size, ".pcd"));
    cloud.check_consistent();
  } catch (const semap::InputError&) {
  }
  return 0;
}
