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

// Whole-file helpers built on AtomicFile.
void write_file_atomically(const std::filesystem::path& target, const std::string& bytes);
// Throws InputError naming the file when it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace semap
