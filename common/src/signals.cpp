#include "semap/common/signals.hpp"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <mutex>
#include <thread>

#include "semap/common/atomic_file.hpp"
#include "semap/common/subprocess.hpp"

namespace semap {

void clean_up_on_termination_signals() {
  static std::once_flag once;
  std::call_once(once, [] {
    sigset_t set;
    sigemptyset(&set);
    for (int s : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&set, s);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
      int sig = 0;
      while (sigwait(&set, &sig) != 0) {
      }
      // First no thread of ours writes on (they wait for the end), then the children given the
      // signal clean up their own temporaries (up to 10 s, then SIGKILL), then it ends.
      remove_live_temporaries();
      stop_live_children(sig, std::chrono::seconds(10));
      ::signal(sig, SIG_DFL);
      sigset_t one;
      sigemptyset(&one);
      sigaddset(&one, sig);
      pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
      ::raise(sig);
      ::_exit(128 + sig);
    }).detach();
  });
}

}  // namespace semap
