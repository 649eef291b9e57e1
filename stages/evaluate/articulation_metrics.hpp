#pragma once
// Articulation models (semap-interact) against the simulator's truth: per interaction the
// joint type, the axis error, the hinge position error (doors) and the range error; the fit is
// put into the world through the true standpoint of the episode, so it is measured alone.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace semap::evaluate {

nlohmann::json articulation_metrics(const std::filesystem::path& articulation, const std::filesystem::path& dataset);
std::string articulation_report(const nlohmann::json& metrics);

}  // namespace semap::evaluate
