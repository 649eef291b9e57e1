#pragma once
// The fuzzers' one helper: the input as a file, since semap's readers take paths (as stages do).
#include <cstddef>
#include <cstdint>
#include <filesystem>

namespace semap::fuzz {

// /dev/shm/semap-fuzz-<pid><suffix>, rewritten with the bytes on every call.
const std::filesystem::path& input_file(const std::uint8_t* data, std::size_t size, const char* suffix);

}  // namespace semap::fuzz
