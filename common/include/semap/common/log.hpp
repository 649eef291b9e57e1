#pragma once
// One logger for every stage, on stderr: "[semap-preprocess] [info] ...".
#include <spdlog/spdlog.h>

#include <string>

namespace semap {

void init_logging(const std::string& program, bool verbose);
spdlog::logger& log();

}  // namespace semap
