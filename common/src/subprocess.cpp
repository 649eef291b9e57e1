#include "semap/common/subprocess.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "semap/common/error.hpp"

namespace semap {
namespace fs = std::filesystem;

namespace {

// Children started and not yet reaped, for stop_live_children.
std::mutex& children_mutex() {
  static std::mutex* m = new std::mutex;  // never destroyed: a signal may come at exit
  return *m;
}
std::set<pid_t>& live_children() {
  static std::set<pid_t>* children = new std::set<pid_t>;
  return *children;
}
void forget_child(pid_t pid) {
  std::lock_guard lock(children_mutex());
  live_children().erase(pid);
}

fs::path temp_capture(const char* what) {
  char pattern[] = "/tmp/semap-capture-XXXXXX";
  const int fd = ::mkstemp(pattern);
  if (fd < 0) throw InternalError(std::string("cannot create a file for child ") + what);
  ::close(fd);
  return pattern;
}

std::string slurp_and_remove(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  std::error_code ec;
  fs::remove(path, ec);
  return out.str();
}
}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const ProcessOptions& options)
    : start_(std::chrono::steady_clock::now()), capture_(options.capture_output) {
  if (argv.empty()) throw InternalError("empty command line");
  if (capture_) {
    stdout_file_ = temp_capture("stdout");
    stderr_file_ = temp_capture("stderr");
  }
  // Everything the child needs is prepared before fork: only async-signal-safe calls after.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string cwd = options.working_directory ? options.working_directory->string() : "";
  const bool die_with_parent = options.die_with_parent;
  int exec_error_pipe[2];
  if (::pipe2(exec_error_pipe, O_CLOEXEC) != 0) throw InternalError("pipe failed");
  pid_ = ::fork();
  if (pid_ < 0) throw InternalError(std::string("fork failed: ") + std::strerror(errno));
  if (pid_ == 0) {
    ::close(exec_error_pipe[0]);
    sigset_t none;  // a parent that waits for its signals in a thread blocks them; the child must not
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (die_with_parent) ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (capture_) {
      const int out = ::open(stdout_file_.c_str(), O_WRONLY | O_TRUNC);
      const int err = ::open(stderr_file_.c_str(), O_WRONLY | O_TRUNC);
      ::dup2(out, STDOUT_FILENO);
      ::dup2(err, STDERR_FILENO);
    }
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) {
      int e = errno;
      (void)!::write(exec_error_pipe[1], &e, sizeof e);
      ::_exit(127);
    }
    ::execvp(args[0], args.data());
    int e = errno;
    (void)!::write(exec_error_pipe[1], &e, sizeof e);
    ::_exit(127);
  }
  {
    std::lock_guard lock(children_mutex());
    live_children().insert(pid_);
  }
  ::close(exec_error_pipe[1]);
  int child_errno = 0;
  const ssize_t got = ::read(exec_error_pipe[0], &child_errno, sizeof child_errno);
  ::close(exec_error_pipe[0]);
  if (got == sizeof child_errno) {
    ::waitpid(pid_, nullptr, 0);
    reaped_ = true;
    forget_child(pid_);
    throw InternalError("cannot start " + argv[0] + ": " + std::strerror(child_errno));
  }
}

ChildProcess::~ChildProcess() {
  if (!reaped_ && pid_ > 0) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    forget_child(pid_);
  }
  std::error_code ec;
  if (capture_ && !stdout_file_.empty()) {
    fs::remove(stdout_file_, ec);
    fs::remove(stderr_file_, ec);
  }
}

bool ChildProcess::running() {
  if (reaped_) return false;
  siginfo_t info{};
  // WNOWAIT: look without reaping, so wait() still gets the rusage.
  if (::waitid(P_PID, id_t(pid_), &info, WEXITED | WNOHANG | WNOWAIT) != 0) return false;
  return info.si_pid == 0;
}

void ChildProcess::kill(int signal_number) {
  if (!reaped_) ::kill(pid_, signal_number);
}

ProcessResult ChildProcess::wait() {
  ProcessResult result;
  if (reaped_) throw InternalError("process already waited for");
  int status = 0;
  struct rusage usage{};
  while (::wait4(pid_, &status, 0, &usage) < 0) {
    if (errno != EINTR) throw InternalError(std::string("wait failed: ") + std::strerror(errno));
  }
  reaped_ = true;
  forget_child(pid_);
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  result.cpu_seconds = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                       double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
  result.peak_rss_mb = double(usage.ru_maxrss) / 1024.0;  // Linux reports kilobytes
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  if (capture_) {
    result.stdout_text = slurp_and_remove(stdout_file_);
    result.stderr_text = slurp_and_remove(stderr_file_);
  }
  return result;
}

void stop_live_children(int signal_number, std::chrono::seconds grace) {
  std::set<pid_t> children;
  {
    std::lock_guard lock(children_mutex());
    children = live_children();
  }
  for (pid_t pid : children) ::kill(pid, signal_number);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  auto exited = [](pid_t pid) {
    siginfo_t info{};
    // WNOWAIT: the thread that waits for the child still reaps it
    return ::waitid(P_PID, id_t(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid != 0;
  };
  for (pid_t pid : children) {
    while (!exited(pid) && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!exited(pid)) ::kill(pid, SIGKILL);
  }
}

ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options) {
  ChildProcess child(argv, options);
  return child.wait();
}

fs::path executable_directory() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InternalError("cannot find the running executable");
  return self.parent_path();
}

}  // namespace semap
