#pragma once
// Horizontal surfaces (semap-surfaces) against the truth. Simulated: every truth surface of the
// model (counter tops, tables, shelves) against the surfaces found, by area overlap on a 2 cm
// grid at matching heights (within 5 cm): found (half its area covered), in one piece (one
// surface covers it, and that surface is no other truth surface's too), height error; the found
// surfaces that lie on none (false). Real labelled clouds (mOSD): the largest surface's points
// against the points labelled table, as intersection over union of the valid points.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <string>

namespace semap::evaluate {

nlohmann::json surface_metrics(const std::filesystem::path& surfaces, const std::filesystem::path& poses, const std::filesystem::path& dataset);
nlohmann::json labelled_surface_metrics(const std::filesystem::path& surfaces, const std::filesystem::path& cloud);
std::string surface_report(const nlohmann::json& metrics);
// Per truth surface of a simulated dataset (by its object's id): the laser points on its top face
// in the scan that saw most of them, seen from above. Fewer than 500 (Trevor et al.'s per-scan
// bar): no stage can find it from these scans.
std::map<std::string, std::size_t> top_face_points_best_scan(const std::filesystem::path& dataset);
inline constexpr std::size_t kObservableTopPoints = 500;

}  // namespace semap::evaluate
