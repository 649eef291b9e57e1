#pragma once
// Planes, fixtures and front hypotheses against the simulator's truth (Blodow et al. V-A, V-B).
// The map's frame is put in the world's through the first scan (which anchors the map): its
// pose in the poses file against its true pose.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace semap::evaluate {

struct InterpretationInputs {
  std::filesystem::path poses, dataset, planes, fixtures, hypotheses;  // fixtures, hypotheses may be empty
};

struct InterpretationParams {
  double handle_match = 0.05;  // m: a detected handle's centre this close (in the front plane) matches
  double knob_match = 0.04;
  double plane_margin = 0.05;  // m: a plane's centroid this close to a truth box belongs to it
};

// The figures as JSON (planes, handles, knobs, fronts) and a markdown report of them.
nlohmann::json interpretation_metrics(const InterpretationInputs& in, const InterpretationParams& params);
std::string interpretation_report(const nlohmann::json& metrics);

}  // namespace semap::evaluate
