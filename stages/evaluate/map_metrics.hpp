#pragma once
// The semantic map against the simulator's truth (Blodow et al. VI, VII-A): objects per type,
// each container matched to the truth front it opens by, its type, pose and extents; handles on
// the right fronts; the paper's three queries answered on the map and on a map made of the
// truth's own objects, the answers compared object by object.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "semap/common/image.hpp"

namespace semap::evaluate {

struct MapInputs {
  std::filesystem::path map, poses, dataset;
};

nlohmann::json map_metrics(const MapInputs& in);
// From above: the truth's fronts, appliances, counter tops and tables wide in grey, the map's
// containers (blue) and counter tops and tables (green) thin over them, in the world frame.
Image map_over_truth(const MapInputs& in);
std::string map_report(const nlohmann::json& metrics);

}  // namespace semap::evaluate
