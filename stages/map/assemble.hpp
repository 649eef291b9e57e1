#pragma once
// One semantic map from what the pipeline found (Blodow et al. VI): the planes give walls,
// floor, ceiling and horizontal surfaces; the front hypotheses give fronts with their handles
// and knobs; an opened front gives its container (a drawer, a cupboard, or by the evidence an
// oven, a dishwasher, a refrigerator) with the joint learned from opening it; the containers
// under a counter top are one kitchenette with it. Neighbouring fronts' edges are snapped.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "fronts.hpp"
#include "plane_set.hpp"
#include "semantic_map.hpp"
#include "surface_file.hpp"

namespace semap::semantic_map {

// One interaction of semap-interact's articulation file, with what puts it into the map.
struct Opening {
  std::string name;                    // interaction_NNN
  JointType type = JointType::None;    // prismatic or revolute; None: not articulated
  Eigen::Vector3d axis = Eigen::Vector3d::Zero(), origin = Eigen::Vector3d::Zero();  // the standpoint's frame
  double range = 0;                    // m or rad
  double depth = 0;                    // m, NaN where the front was not measured
  std::optional<Eigen::Isometry3d> map_from_standpoint;  // none: not registered to the map
};
// InputError naming the file when it is not an articulation artifact with the map's datasets.
std::vector<Opening> read_openings(const std::filesystem::path& path);

struct Params {
  double snap_distance = 0.02;     // m: front edges this close become one
  double front_thickness = 0.02;   // m: a front's box (the scans see its face only)
  double surface_thickness = 0.03;  // m: a plane's box, behind its face
  double fridge_min_height = 0.9;   // m: taller than a cupboard door under a 0.9 m counter (about 0.8 m); built-in fridges are 0.9 m up
  double knob_reach = 0.3;          // m: control knobs this far above a bottom-hinged door make it an oven
  double kitchenette_reach = 1.0;   // m: a container under a counter top's outline with its top at most this far below it is in its kitchenette
  double min_depth = 0.05;          // m: a container measured shallower has no depth (its front stays alone)
  double surface_match_height = 0.05;  // m: a surface of the scans this close to a plane's top height, overlapping it, is that plane
  double table_min_height = 0.5, table_max_height = 1.0;  // m above the floor: a surface of the scans with no container under it is a table
  double table_min_depth = 0.45;   // m: and at least this deep (shelf boards are about 0.35 m)
  std::int64_t timepoint = 0;       // unix seconds of the recording
};

struct Inputs {
  const planes::PlaneSet* planes = nullptr;  // null: not given
  const fixtures::FixtureSet* fixtures = nullptr;
  const std::vector<fronts::Hypothesis>* hypotheses = nullptr;
  const std::vector<Opening>* openings = nullptr;
  const surfaces::SurfaceFile* surfaces = nullptr;  // semap-surfaces' surfaces in the map's frame
};

SemanticMap assemble_map(const Inputs& inputs, const Params& params);

// Edges of fronts on one plane, (low, high) rectangles in its (u, v): an edge within `distance`
// of a neighbour's facing edge (a gap or an overlap) or of its aligned edge moves to their mean.
// Returns how many edges moved.
std::size_t snap_edges(std::vector<Eigen::Vector2d>& low, std::vector<Eigen::Vector2d>& high, double distance);

}  // namespace semap::semantic_map
