#pragma once
// The simulator's parameters ([simulate]) and what they build: the scene (a generated kitchen
// or a URDF scene in a room) and the sensors. Shared by semap-simulate and the exploration
// loop, which needs the same scene for its truth (coverage, where the robot can drive).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "path.hpp"
#include "scene.hpp"
#include "semap/common/config.hpp"
#include "simulate.hpp"
#include "urdf_scene.hpp"

namespace semap::simulate {

const std::vector<ParamSpec>& simulate_params();

ScanParams scan_params(const Config& config);
// The drive between scan poses: base laser and odometry noise.
PathParams path_params(const Config& config);

// The generated kitchen for `seed`, or the URDF scene enclosed in a room; joints opened as
// `open` says. `urdf_text` (if given) receives the expanded URDF of a URDF scene, `skipped` the
// mesh visuals left out because their files are missing (simulate.skip_missing_meshes).
Scene scene_from_config(const Config& config, const std::optional<std::filesystem::path>& urdf, std::uint64_t seed,
                        std::string* urdf_text = nullptr, std::vector<SkippedVisual>* skipped = nullptr);

}  // namespace semap::simulate
