#pragma once
// Child processes for the runner and the end-to-end tests: exit status, wall and CPU time,
// peak memory; output optionally captured.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace semap {

struct ProcessOptions {
  std::optional<std::filesystem::path> working_directory;
  bool capture_output = false;  // else stdout/stderr are inherited
  bool die_with_parent = true;  // a killed runner must not leave stages writing behind it
};

struct ProcessResult {
  int exit_code = -1;     // -1 when killed by a signal
  int signal = 0;         // the signal that ended it, or 0
  double wall_seconds = 0;
  double cpu_seconds = 0;  // user + system
  double peak_rss_mb = 0;
  std::string stdout_text;
  std::string stderr_text;
};

class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const ProcessOptions& options = {});
  ~ChildProcess();  // kills and reaps a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running();              // not yet exited (reaps nothing)
  void kill(int signal_number);
  ProcessResult wait();

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  std::chrono::steady_clock::time_point start_;
  std::filesystem::path stdout_file_, stderr_file_;
  bool capture_ = false;
};

// Sends `signal_number` to every child this process started and has not reaped, then waits up
// to `grace` for them to end and kills the rest: a terminated runner stops its stage cleanly.
void stop_live_children(int signal_number, std::chrono::seconds grace);

// Starts and waits. Throws InternalError when the program cannot be started.
ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options = {});

// The folder of the running executable (so the runner finds its stages beside itself).
std::filesystem::path executable_directory();

}  // namespace semap
