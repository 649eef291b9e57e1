#pragma once
// The front that moved (Blodow et al. V-C): the points of the scan after opening with no point
// of the scan before within a radius, or, with both scans' sensors known, where the scan before
// saw past them along their beams (a front's edge a few cm from a static surface: a fridge
// door's bottom 2 cm over the floor), cleaned of isolated points, clustered; the cluster at the
// gripper's final position is the front. Seen along its opening direction (a drawer's axis, an
// opened door's normal) its extent gives width and height; the depth comes from what opening
// uncovered.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "articulation.hpp"

namespace semap::interact {

struct DiffParams {
  double diff_radius = 0.03;       // m: an after-point with a before-point this close did not move ...
  double beam_tolerance_deg = 0.2;  // ... unless the before-points on beams this close to its own all lie diff_radius farther (0: off)
  double min_common = 0.5;         // share of the after-points unmoved: less, the scans are not of one standpoint
  double outlier_radius = 0.05;    // m: radius outlier removal of the difference ...
  std::size_t outlier_neighbours = 3;  // ... keeps points with this many neighbours
  double cluster_tolerance = 0.10;  // m
  std::size_t min_cluster = 30;     // points
  double front_reach = 0.5;         // m: the front's cluster has a point this close to the gripper's final position
  double door_thickness = 0.04;     // m: a door's points lie this close to its opened plane
};

struct FrontMeasure {
  bool valid = false;
  std::string why;                          // when not valid
  std::vector<Eigen::Vector3f> difference;  // after-only points, isolated ones removed
  std::vector<std::uint32_t> front;         // indices into difference: the front that moved
  std::vector<std::uint32_t> face_index;    // indices into difference: the front's face, whose outline gives width and height
  std::vector<Eigen::Vector3f> face;        // those points, moved along their beams onto the face's plane when the sensor is known
  double width = 0, height = 0;             // m, seen along the opening direction
  std::vector<Eigen::Vector3d> outline;     // the measured rectangle's corners on the face's plane (frame of the scans)
  double depth = 0;                         // m: drawer: the distance between its front planes before and after (the paper's depth); door: the cupboard behind it
  Eigen::Vector3d view = Eigen::Vector3d::Zero();    // the direction the front was seen along
  Eigen::Vector3d across = Eigen::Vector3d::Zero();  // width is measured along this, height along upright
  Eigen::Vector3d upright = Eigen::Vector3d::Zero();
};

// A laser line's or sweep's points (in beam order, from `sensor`) without its mixed returns
// at depth edges: semap-preprocess's veiling test at `min_angle_deg` (0: every finite point).
std::vector<Eigen::Vector3f> unveiled_points(const std::vector<Eigen::Vector3f>& beams, const Eigen::Vector3f& sensor,
                                             double min_angle_deg);

// `after_sensor`: where the laser of the scan after was (its frame); given, the front's face
// points are moved along their beams onto the face's plane before its outline is taken (range
// noise runs along the beam, and the outline of noisy points grows with their number).
// `before_sensor`: the laser of the scan before; given both (within 1 cm of each other: one
// standpoint), an after-point the scan before saw past is new however near a before-point is.
// `whole_before`, `whole_after`: the scans before unveiled_points, when `before` and `after` are
// their unveiled points. What is new and the front's cluster are decided without the mixed and
// grazing returns (they differ between the scans by noise alone); the cluster then takes back the
// points of the whole scan after near it that are new against the whole scan before (a door's
// leaf seen edge-on is grazing returns).
FrontMeasure measure_front(const std::vector<Eigen::Vector3f>& before, const std::vector<Eigen::Vector3f>& after,
                           const Articulation& joint, const std::vector<Eigen::Vector3d>& trajectory,
                           const DiffParams& params, const std::optional<Eigen::Vector3d>& after_sensor = std::nullopt,
                           const std::optional<Eigen::Vector3d>& before_sensor = std::nullopt,
                           const std::vector<Eigen::Vector3f>* whole_before = nullptr,
                           const std::vector<Eigen::Vector3f>* whole_after = nullptr);

}  // namespace semap::interact
