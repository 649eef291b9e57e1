#include "semap/common/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "semap/common/error.hpp"

namespace semap {
namespace fs = std::filesystem;

namespace {
std::atomic<unsigned> temp_counter{0};

// Temporary files of processes that died (SIGKILL, power loss) are removed before a new
// write to the same target, so killed runs do not litter the output folder.
void remove_orphaned_temps(const fs::path& folder, const std::string& prefix) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const auto pid_end = name.find('.', prefix.size());
    const pid_t pid = pid_t(std::atol(name.substr(prefix.size(), pid_end - prefix.size()).c_str()));
    if (pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH) fs::remove_all(entry.path(), ec);
  }
}

void fsync_path(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}
// A temporary name beside `target`, hidden and unique per process and write, so concurrent
// stages never share one; creates the folder and clears temporaries of dead processes first.
fs::path temporary_beside(const fs::path& target) {
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw InputError(folder.string(), "cannot create output folder: " + ec.message());
  const std::string prefix = "." + target.filename().string() + ".tmp.";
  remove_orphaned_temps(folder, prefix);
  return folder / (prefix + std::to_string(::getpid()) + "." + std::to_string(temp_counter++));
}

}  // namespace

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)), temp_(temporary_beside(target_)) {}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)), temp_(std::move(other.temp_)), committed_(other.committed_) {
  other.committed_ = true;  // the moved-from object must not delete the file
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  if (committed_) return;
  fsync_path(temp_);
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    throw InternalError("cannot rename " + temp_.string() + " to " + target_.string() + ": " +
                        std::strerror(errno));
  }
  committed_ = true;
}

AtomicDirectory::AtomicDirectory(fs::path target) : target_(std::move(target)) {
  if (target_.filename().empty()) target_ = target_.parent_path();  // "dir/" names the folder
  temp_ = temporary_beside(target_);
  fs::create_directories(temp_);
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

void AtomicDirectory::commit() {
  if (committed_) return;
  std::error_code ec;
  fs::path old;
  if (fs::exists(target_)) {
    old = target_.parent_path() / ("." + target_.filename().string() + ".tmp." + std::to_string(::getpid()) + ".old");
    fs::remove_all(old, ec);
    fs::rename(target_, old, ec);
    if (ec) throw InternalError("cannot move " + target_.string() + " aside: " + ec.message());
  }
  fs::rename(temp_, target_, ec);
  if (ec) throw InternalError("cannot rename " + temp_.string() + " to " + target_.string() + ": " + ec.message());
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

void write_file_atomically(const fs::path& target, const std::string& bytes) {
  AtomicFile file(target);
  {
    std::ofstream out(file.temp_path(), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) throw InternalError("cannot write " + file.temp_path().string());
  }
  file.commit();
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), "read error");
  return buffer.str();
}

}  // namespace semap
