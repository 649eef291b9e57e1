#pragma once
// Shared by the evaluations: the dataset's truth.json, and the summaries every table uses.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "semap/common/error.hpp"
#include "semap/common/geometry.hpp"

namespace semap::evaluate {

// InputError naming the file when it is missing or not JSON.
inline nlohmann::json truth_json(const std::filesystem::path& dataset) {
  const std::filesystem::path path = dataset / "truth.json";
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot be read (is this a simulated dataset?)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string(), std::string("not JSON: ") + e.what());
  }
}

inline double median(const std::vector<double>& v) { return median_and_mad(v).median; }  // 0 for none
inline double worst(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

}  // namespace semap::evaluate
