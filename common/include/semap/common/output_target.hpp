#pragma once
// What a stage may write to. Every output path is checked before the stage does any work, so a
// mistyped --out costs one line (exit code 2) and never a user's files: a file output must be a
// regular file or absent (never a device, a FIFO or a folder); a folder output, which replaces
// its whole target, must be absent, empty, or a folder semap wrote (its provenance.toml lists
// every file in it), and must hold no input; the folder an output goes in must be a folder that
// can be written, on a device with space left.
#include <filesystem>
#include <string>
#include <vector>

namespace semap {

enum class OutputKind {
  File,        // one file, replaced by rename
  Folder,      // a folder artifact (a dataset), replaced whole
  WorkFolder,  // a folder the stage fills in place and keeps (exploration's runs)
};

// Throws InputError naming `target` (the path the user gave) when the stage must not write it.
void check_output_target(const std::filesystem::path& target, OutputKind kind,
                         const std::vector<std::filesystem::path>& inputs);

// An InputError naming `target` that says why writing it failed ("no space left on the
// device", "read-only file system", "... is not a folder"), from errno and the folder's state.
[[noreturn]] void throw_write_failure(const std::filesystem::path& target, int error_number);
// Why nothing can be written where `target` goes now (read-only, full, a file for a folder), or
// "" when something can: tells a failed library write (HDF5, PNG) the user can fix from a bug.
std::string why_unwritable(const std::filesystem::path& target);

// True for the names of semap's temporaries (".NAME.tmp.PID.N", ".NAME.tmp.PID.old").
bool is_semap_temporary(const std::string& file_name);

}  // namespace semap
