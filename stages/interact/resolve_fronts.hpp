#pragma once
// Ambiguous front hypotheses resolved by opening (Blodow et al. V-C): each opened front, put
// back where it was closed (the joint's motion undone) and into the map (the scan before
// registered to it), is the hypothesis of the fixture that was pulled: its rectangle in its
// front plane, no longer ambiguous.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "articulation.hpp"
#include "fronts.hpp"
#include "semap/common/pointcloud.hpp"
#include "temporal_difference.hpp"

namespace semap::interact {

struct Opening {
  std::string name;
  Articulation joint;
  FrontMeasure front;
  std::vector<Eigen::Vector3d> trajectory;  // in the standpoint's frame
  std::vector<Eigen::Vector3f> before;      // the scan before, in the standpoint's frame
  Eigen::Isometry3d map_from_standpoint_guess = Eigen::Isometry3d::Identity();  // from the scan's odometry
};

struct ResolveReport {
  std::size_t resolved = 0;
  std::vector<std::string> notes;  // per opening that resolved nothing: why
  // Per opening, in order: the scan before registered to the map (map from standpoint), and
  // the map's handle that was pulled (-1: none); what puts the joint into the map.
  std::vector<std::optional<Eigen::Isometry3d>> map_from_standpoint;
  std::vector<int> handle;
};

// `hypotheses` as semap-fronts made them; returns them with every opened front's replaced by
// the measured one (hypotheses whose fixtures were not opened are kept as they were).
std::vector<fronts::Hypothesis> resolve_fronts(const PointCloud& map, const planes::PlaneSet& planes, const fixtures::FixtureSet& fixtures,
                                               const std::vector<fronts::Hypothesis>& hypotheses, const std::vector<Opening>& openings,
                                               ResolveReport& report);

}  // namespace semap::interact
