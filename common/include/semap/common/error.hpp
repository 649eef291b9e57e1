#pragma once
// Errors that map to the stage contract's exit codes: a user's mistake (bad input file,
// bad config) is exit code 2 with one line naming the file; anything else is exit code 1.
#include <stdexcept>
#include <string>

namespace semap {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;

// Bad input or config. `what()` is the full one-line message: "FILE: problem".
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& problem)
      : std::runtime_error(file.empty() ? problem : file + ": " + problem),
        file_(file), problem_(problem) {}
  const std::string& file() const { return file_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::string problem_;
};

// A broken invariant inside semap: a bug or an environment failure (disk full, ...).
class InternalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Collapses a message to one line so that a caller's output stays "one line per error".
std::string one_line(std::string text);

}  // namespace semap
