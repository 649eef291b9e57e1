#pragma once
// Progress of long work: a bar on a terminal, a line every 10% (or 10 s) in a log file.
// advance() may be called from any thread.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace semap {

class Progress {
 public:
  Progress(std::string label, std::uint64_t total);
  ~Progress();  // finishes the bar
  void advance(std::uint64_t count = 1);
  void finish();

 private:
  void report(std::uint64_t done, bool final);
  std::string label_;
  std::uint64_t total_;
  std::atomic<std::uint64_t> done_{0};
  std::atomic<bool> finished_{false};
  bool terminal_;
  std::mutex print_mutex_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace semap
