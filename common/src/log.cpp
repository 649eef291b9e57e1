#include "semap/common/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace semap {
namespace {
std::shared_ptr<spdlog::logger>& logger_slot() {
  static std::shared_ptr<spdlog::logger> logger;
  return logger;
}
}  // namespace

void init_logging(const std::string& program, bool verbose) {
  auto logger = spdlog::stderr_color_mt(program);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  logger->set_level(verbose ? spdlog::level::debug : spdlog::level::info);
  logger_slot() = logger;
}

spdlog::logger& log() {
  auto& logger = logger_slot();
  if (!logger) {
    logger = spdlog::stderr_color_mt("semap");
    logger->set_pattern("[%H:%M:%S.%e] [%n] [%^%l%$] %v");
  }
  return *logger;
}

}  // namespace semap
