#include "semap/common/threads.hpp"

#include <omp.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <opencv2/core.hpp>
#include <exception>
#include <thread>
#include <vector>

namespace semap {
namespace {
std::atomic<int> current_limit{0};
}

int hardware_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

int thread_count() {
  const int limit = current_limit.load();
  return limit > 0 ? limit : hardware_threads();
}

ThreadLimit::ThreadLimit(int threads) : threads_(threads > 0 ? threads : hardware_threads()) {
  tbb_control_ = std::make_shared<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads_));
  omp_set_num_threads(threads_);
  cv::setNumThreads(threads_);
  current_limit = threads_;
}

ThreadLimit::~ThreadLimit() { current_limit = 0; }

void parallel_for_each_index(std::size_t n, const std::function<void(std::size_t)>& body) {
  std::vector<std::exception_ptr> errors(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    try {
      body(i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace semap
