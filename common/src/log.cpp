#include "semap/common/log.hpp"

#include <spdlog/details/log_msg_buffer.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <mutex>
#include <vector>

namespace semap {
namespace {

enum class Mode { Passing, Holding, ReleaseOnNext };

class HoldingSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  HoldingSink() : target_(std::make_shared<spdlog::sinks::stderr_color_sink_mt>()) {}
  void set_mode(Mode mode) {
    std::lock_guard lock(mutex_);
    mode_ = mode;
  }
  void release() {
    std::lock_guard lock(mutex_);
    write_held();
    mode_ = Mode::Passing;
  }
  void discard() {
    std::lock_guard lock(mutex_);
    held_.clear();
    mode_ = Mode::Passing;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (mode_ == Mode::Holding) {
      held_.emplace_back(msg);
      return;
    }
    if (mode_ == Mode::ReleaseOnNext) {
      write_held();
      mode_ = Mode::Passing;
    }
    target_->log(msg);
  }
  void flush_() override { target_->flush(); }
  void set_pattern_(const std::string& pattern) override { target_->set_pattern(pattern); }
  void set_formatter_(std::unique_ptr<spdlog::formatter> formatter) override { target_->set_formatter(std::move(formatter)); }

 private:
  void write_held() {
    for (const auto& m : held_) target_->log(m);
    held_.clear();
  }
  std::shared_ptr<spdlog::sinks::sink> target_;
  std::vector<spdlog::details::log_msg_buffer> held_;
  Mode mode_ = Mode::Passing;
};

struct State {
  std::shared_ptr<HoldingSink> sink = std::make_shared<HoldingSink>();
  std::shared_ptr<spdlog::logger> logger;
};

State& state() {
  static State s;
  return s;
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& name) {
  auto logger = std::make_shared<spdlog::logger>(name, state().sink);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  return logger;
}

}  // namespace

void init_logging(const std::string& program, bool verbose) {
  state().logger = make_logger(program);
  state().logger->set_level(verbose ? spdlog::level::debug : spdlog::level::info);
}

spdlog::logger& log() {
  if (!state().logger) state().logger = make_logger("semap");
  return *state().logger;
}

void hold_log() { state().sink->set_mode(Mode::Holding); }
void release_log_on_next_line() { state().sink->set_mode(Mode::ReleaseOnNext); }
void release_log() { state().sink->release(); }
void discard_held_log() { state().sink->discard(); }

}  // namespace semap
