// The HDF5 artifact readers on arbitrary bytes: a raw scan (sweeps, images) and registration's
// poses, each InputError or a value. HDF5 itself parses the file: a crash inside libhdf5 is a
// finding too (reported, not fixable here).
#include "fuzz_support.hpp"
#include "semap/common/error.hpp"
#include "semap/common/raw_scan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& path = semap::fuzz::input_file(data, size, ".h5");
  try {
    semap::read_raw_scan(path);
  } catch (const semap::InputError&) {
  }
  try {
    semap::read_scan_poses(path);
  } catch (const semap::InputError&) {
  }
  return 0;
}
