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
#include <vector>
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

// Observable, one definition for every evaluation: the scans the detecting rule works from hold
// at least the laser points it needs on the object, and whatever was found was observable. The
// surfaces' per-scan rule works from one scan (500 top-face points, Trevor et al.'s rule); handles
// and knobs are found in the registered map of all scans (10 points: a bar 1.5 cm tall is
// crossed by one tilt line at 2 m, about 20 points).
inline constexpr std::size_t kObservableFixturePoints = 10;
inline constexpr std::size_t kObservableFrontPoints = 100;  // fronts: a 20 x 40 cm face at 3 cm spacing has about 90
// For every truth object (truth.json's order), the laser points all the dataset's scans have on it.
std::vector<std::size_t> object_points_all_scans(const std::filesystem::path& dataset);

}  // namespace semap::evaluate
