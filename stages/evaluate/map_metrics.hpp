#pragma once
// The semantic map against the simulator's truth (Blodow et al. VI, VII-A): objects per type,
// each container matched to the truth front it opens by, its type, pose and extents; handles on
// the right fronts; the paper's three queries answered on the map and on a map made of the
// truth's own objects, the answers compared object by object.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "semantic_map.hpp"
#include "semap/common/image.hpp"

namespace semap::evaluate {

struct MapInputs {
  std::filesystem::path map, poses, dataset;
};

nlohmann::json map_metrics(const MapInputs& in);
// Of the map's surfaces centred over a truth counter top or table, the one nearest its top's
// height, then the larger (a surface one scan saw 10 cm above a counter is not the counter); -1
// for none.
int surface_over(const semantic_map::MapObject& truth, const std::vector<const semantic_map::MapObject*>& surfaces);
// From above: the truth's fronts, appliances, counter tops and tables wide in grey, the map's
// containers (blue) and counter tops and tables (green) thin over them, in the world frame.
Image map_over_truth(const MapInputs& in);
std::string map_report(const nlohmann::json& metrics);

}  // namespace semap::evaluate
