#pragma once
// Shared by the evaluations: the dataset's truth.json, and the summaries every table uses.
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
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

// An object of the truth with its box in the world.
struct TruthBox {
  std::string id, type, parent;  // parent "" for none
  std::string container;         // fronts: the container they open (truth.json's "container"), "" if not given
  std::string front;             // knobs: the front they belong to, "" for none
  Eigen::Vector3d centre, extents;
  Eigen::Matrix3d rotation;
  bool contains(const Eigen::Vector3d& p, double margin) const {
    return ((rotation.transpose() * (p - centre)).cwiseAbs() - extents / 2).maxCoeff() <= margin;
  }
  std::array<Eigen::Vector3d, 8> corners() const {
    std::array<Eigen::Vector3d, 8> c;
    for (int k = 0; k < 8; ++k)
      c[std::size_t(k)] = centre + rotation * Eigen::Vector3d((k & 1 ? 0.5 : -0.5) * extents.x(), (k & 2 ? 0.5 : -0.5) * extents.y(),
                                                              (k & 4 ? 0.5 : -0.5) * extents.z());
    return c;
  }
};

// The truth's objects; InputError naming truth.json when they are not as documented.
std::vector<TruthBox> read_truth(const std::filesystem::path& dataset);
// The world from the map: the first scan's true pose against its pose in the poses file.
Eigen::Isometry3d world_from_map(const std::filesystem::path& poses, const std::filesystem::path& dataset);

inline double median(const std::vector<double>& v) { return median_and_mad(v).median; }  // 0 for none
inline double worst(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

}  // namespace semap::evaluate
