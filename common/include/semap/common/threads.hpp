#pragma once
// `--threads N` caps every thread pool semap uses together: TBB, OpenMP (PCL), OpenCV, and
// Ceres (which takes the count per solve: pass thread_count() to Solver::Options).
#include <cstddef>
#include <functional>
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

// body(i) for every i in [0, n), in parallel (TBB, within the thread limit); the files of a
// folder stage, each written on its own. When some throw, the exception of the smallest i is
// rethrown once all have ended: the same error whatever the timing.
void parallel_for_each_index(std::size_t n, const std::function<void(std::size_t)>& body);
int thread_count();  // the limit in force (all cores when none was set)

}  // namespace semap
