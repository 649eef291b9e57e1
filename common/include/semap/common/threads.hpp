#pragma once
// `--threads N` caps every thread pool semap uses together: TBB, OpenMP (PCL), OpenCV, and
// Ceres (which takes the count per solve: pass thread_count() to Solver::Options).
#include <memory>

namespace semap {

class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);  // threads <= 0: all cores
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;
  int threads() const { return threads_; }

 private:
  int threads_;
  std::shared_ptr<void> tbb_control_;
};

int hardware_threads();
int thread_count();  // the limit in force (all cores when none was set)

}  // namespace semap
