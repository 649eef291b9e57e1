#include "semap/common/progress.hpp"

#include <unistd.h>

#include <cstdio>

#include "semap/common/log.hpp"

namespace semap {

Progress::Progress(std::string label, std::uint64_t total)
    : label_(std::move(label)), total_(total), terminal_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()), last_print_(start_) {}

Progress::~Progress() { finish(); }

void Progress::advance(std::uint64_t count) {
  const std::uint64_t done = done_.fetch_add(count, std::memory_order_relaxed) + count;
  report(done, false);
}

void Progress::finish() {
  if (finished_.exchange(true)) return;
  report(done_.load(), true);
}

void Progress::report(std::uint64_t done, bool final) {
  // Workers never wait on the printer: a busy printer means this update is skipped.
  std::unique_lock lock(print_mutex_, std::defer_lock);
  if (final) lock.lock();
  else if (!lock.try_lock()) return;
  const auto now = std::chrono::steady_clock::now();
  const double fraction = total_ ? std::min(1.0, double(done) / double(total_)) : 1.0;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (terminal_) {
    if (!final && now - last_print_ < std::chrono::milliseconds(100)) return;
    release_log();  // the start-up lines belong above the bar
    last_print_ = now;
    const int width = 30, filled = int(fraction * width);
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% %.1fs", label_.c_str(), filled, "##############################",
                 width - filled, "", int(fraction * 100), elapsed);
    if (final) std::fputc('\n', stderr);
    std::fflush(stderr);
    return;
  }
  // In a log: nothing for short work, then a line per 10% at most every 2 s, and a last line.
  const int decile = int(fraction * 10);
  const bool due = elapsed >= 2.0 && now - last_print_ >= std::chrono::seconds(2) && decile > last_decile_;
  if (due || (final && last_decile_ >= 0 && last_decile_ < 10)) {
    last_decile_ = final ? 10 : decile;
    last_print_ = now;
    log().info("{}: {}/{} ({}%) after {:.1f} s", label_, done, total_, int(fraction * 100), elapsed);
  }
}

}  // namespace semap
