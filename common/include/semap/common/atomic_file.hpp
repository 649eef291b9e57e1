#pragma once
// Outputs are written under a temporary name in the target's folder and renamed into place
// only when complete, so a killed stage never leaves a half-written artifact and an existing
// output stays intact until its replacement is whole.
#include <filesystem>
#include <string>

namespace semap {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  // removes the temporary file if commit() was not reached
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  AtomicFile(AtomicFile&& other) noexcept;

  // Where to write now.
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  // fsyncs the temporary file and renames it onto the target.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// The same for a folder of files (a dataset): filled under a temporary name, then swapped in.
class AtomicDirectory {
 public:
  explicit AtomicDirectory(std::filesystem::path target);
  ~AtomicDirectory();  // removes the temporary folder if commit() was not reached
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;
  const std::filesystem::path& temp_path() const { return temp_; }
  // Moves an existing target aside, renames the new folder into place, removes the old one.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// Writes `bytes` to the file's temporary and syncs it; a failure (a full disk, a read-only
// folder) is an InputError naming the target, never the temporary.
void write_temporary(const AtomicFile& file, const std::string& bytes);
// The same for a file inside a temporary folder: `target` is the output a failure names.
void write_whole_file(const std::filesystem::path& path, const std::string& bytes, const std::filesystem::path& target);
// Removes every temporary this process has open and lets no new one start: for a termination
// signal's handler (signals.hpp), just before the process ends.
void remove_live_temporaries();
// Removes the temporaries below `folder` (at any depth) whose writing process is dead; returns
// how many. The runner calls it on its run folder, which it holds locked.
std::size_t remove_dead_temporaries(const std::filesystem::path& folder);

// Whole-file helpers built on AtomicFile.
void write_file_atomically(const std::filesystem::path& target, const std::string& bytes);
// Throws InputError naming the file when it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace semap
