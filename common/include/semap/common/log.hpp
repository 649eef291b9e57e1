#pragma once
// One logger for every stage, on stderr: "[12:00:00.000] [semap-preprocess] [info] ...".
// The start-up lines (command, resolved config) are held back until the stage logs its
// first own line, so a stage that fails on bad input prints just its one error line.
#include <spdlog/spdlog.h>

#include <string>

namespace semap {

void init_logging(const std::string& program, bool verbose);
spdlog::logger& log();

// Start-up lines logged from now on are held back...
void hold_log();
// ...until the next line logged, which first writes them...
void release_log_on_next_line();
// ...or until they are written now (internal errors, progress bars) or dropped (bad input).
void release_log();
void discard_held_log();

}  // namespace semap
