#pragma once
// Content hashes (SHA-256, lower-case hex) for provenance and the runner's cache.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace semap {

std::string sha256_hex(std::string_view bytes);
// Throws InputError naming the file when it cannot be read.
std::string sha256_file(const std::filesystem::path& path);
// A file's SHA-256, or for a folder the SHA-256 of its sorted "relative path TAB sha256" lines
// (every file below it except provenance.toml, which describes the folder itself, and hidden
// files, which are tools' bookkeeping such as Snakemake's .snakemake_timestamp).
std::string content_hash(const std::filesystem::path& path);

}  // namespace semap
