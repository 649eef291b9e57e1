#include "semap/common/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "semap/common/error.hpp"
#include "semap/common/output_target.hpp"

namespace semap {
namespace fs = std::filesystem;

namespace {
std::atomic<unsigned> temp_counter{0};

// The temporaries this process has open, so a termination signal can remove them
// (remove_live_temporaries); once it has, no new one may start.
struct LiveTemporaries {
  std::mutex mutex;
  std::set<fs::path> paths;
  bool closed = false;
};
LiveTemporaries& live() {
  static LiveTemporaries* registry = new LiveTemporaries;  // never destroyed: signals may come at exit
  return *registry;
}
// Once a signal is ending the process, no thread may start or commit a write: it waits here
// for the end (the signal's thread removes the temporaries, then raises the signal).
void wait_if_ending(std::unique_lock<std::mutex>& lock) {
  while (live().closed) {
    lock.unlock();
    std::this_thread::sleep_for(std::chrono::seconds(1));
    lock.lock();
  }
}
void wait_if_ending() {
  std::unique_lock lock(live().mutex);
  wait_if_ending(lock);
}
void register_temporary(const fs::path& path) {
  std::unique_lock lock(live().mutex);
  wait_if_ending(lock);
  live().paths.insert(path);
}
void unregister_temporary(const fs::path& path) {
  std::lock_guard lock(live().mutex);
  live().paths.erase(path);
}

// The process a temporary's name says wrote it (".NAME.tmp.PID.N"), when it is dead.
bool writer_is_dead(const std::string& name) {
  const auto at = name.rfind(".tmp.");
  const pid_t pid = pid_t(std::atol(name.c_str() + at + 5));
  return pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH;
}

// Temporary files of processes that died (SIGKILL, power loss) are removed before a new
// write to the same target, so killed runs do not litter the output folder.
void remove_orphaned_temps(const fs::path& folder, const std::string& prefix) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && is_semap_temporary(name) && writer_is_dead(name)) fs::remove_all(entry.path(), ec);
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
  if (ec) throw_write_failure(target, ec.value());
  const std::string prefix = "." + target.filename().string() + ".tmp.";
  remove_orphaned_temps(folder, prefix);
  const fs::path temp = folder / (prefix + std::to_string(::getpid()) + "." + std::to_string(temp_counter++));
  register_temporary(temp);
  return temp;
}

}  // namespace

void remove_live_temporaries() {
  std::lock_guard lock(live().mutex);
  std::error_code ec;
  for (const auto& path : live().paths) fs::remove_all(path, ec);
  live().paths.clear();
  live().closed = true;
}

std::size_t remove_dead_temporaries(const fs::path& folder) {
  std::vector<fs::path> dead;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!is_semap_temporary(name) || !writer_is_dead(name)) continue;
    dead.push_back(it->path());
    if (it->is_directory()) it.disable_recursion_pending();
  }
  for (const auto& path : dead) fs::remove_all(path, ec);
  return dead.size();
}

void write_temporary(const AtomicFile& file, const std::string& bytes) { write_whole_file(file.temp_path(), bytes, file.target()); }

void write_whole_file(const fs::path& path, const std::string& bytes, const fs::path& target) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw_write_failure(target, errno);
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw_write_failure(target, error);
    }
    done += std::size_t(n);
  }
  // A full disk can show only when the data reaches it: at fsync or close.
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int error = errno;
    ::close(fd);
    throw_write_failure(target, error);
  }
  if (::close(fd) != 0) throw_write_failure(target, errno);
}

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)), temp_(temporary_beside(target_)) {}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : target_(std::move(other.target_)), temp_(std::move(other.temp_)), committed_(other.committed_) {
  other.committed_ = true;  // the moved-from object must not delete the file
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
    unregister_temporary(temp_);
  }
}

void AtomicFile::commit() {
  if (committed_) return;
  wait_if_ending();
  fsync_path(temp_);
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) throw_write_failure(target_, errno);
  committed_ = true;
  unregister_temporary(temp_);
}

AtomicDirectory::AtomicDirectory(fs::path target) : target_(std::move(target)) {
  if (target_.filename().empty()) target_ = target_.parent_path();  // "dir/" names the folder
  temp_ = temporary_beside(target_);
  std::error_code ec;
  fs::create_directories(temp_, ec);
  if (ec) throw_write_failure(target_, ec.value());
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
    unregister_temporary(temp_);
  }
}

void AtomicDirectory::commit() {
  if (committed_) return;
  wait_if_ending();
  std::error_code ec;
  fs::path old;
  if (fs::exists(target_)) {
    old = target_.parent_path() / ("." + target_.filename().string() + ".tmp." + std::to_string(::getpid()) + ".old");
    register_temporary(old);
    fs::remove_all(old, ec);
    fs::rename(target_, old, ec);
    if (ec) throw_write_failure(target_, ec.value());
  }
  fs::rename(temp_, target_, ec);
  if (ec) throw_write_failure(target_, ec.value());
  committed_ = true;
  unregister_temporary(temp_);
  if (!old.empty()) {
    fs::remove_all(old, ec);
    unregister_temporary(old);
  }
}

void write_file_atomically(const fs::path& target, const std::string& bytes) {
  AtomicFile file(target);
  write_temporary(file, bytes);
  file.commit();
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open for reading");
  // Read straight into a buffer of the file's size: one copy of the file in memory, not two
  // (a stream's buffer and its string), before a reader checks what the file claims.
  std::error_code ec;
  const auto size = fs::is_regular_file(path, ec) ? fs::file_size(path, ec) : 0;
  std::string bytes;
  if (!ec && size > 0) {
    bytes.resize(std::size_t(size));
    in.read(bytes.data(), std::streamsize(size));
    bytes.resize(std::size_t(in.gcount()));
  }
  // What is left (a file that grew, or one with no size: a pipe) the ordinary way.
  std::ostringstream rest;
  if (in) rest << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), "read error");
  if (rest.tellp() > 0) bytes += rest.str();
  return bytes;
}

}  // namespace semap
