#pragma once
// SLAM's trajectory (semap-slam's slam_poses) against the simulator's true drive: position and
// heading error at every sample and at the scan poses, beside the odometry's own error over the
// same drive (both start at the first scan pose's truth, so no alignment is needed).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace semap::evaluate {

nlohmann::json slam_metrics(const std::filesystem::path& slam_poses, const std::filesystem::path& dataset);
std::string slam_report(const nlohmann::json& metrics);

}  // namespace semap::evaluate
