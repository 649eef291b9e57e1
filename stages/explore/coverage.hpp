#pragma once
// Coverage of an exploration: the scene's surfaces sampled by area, each sample a patch of
// `spacing` x `spacing`. A patch is observable when the laser could see it from somewhere the
// robot can stand (line of sight, within the laser's tilt range, not grazing), and observed when
// a registered point lies on it: within `distance` of the true surface along its normal and
// within the patch sideways. Coverage is observed over observable.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "poses.hpp"
#include "raycaster.hpp"
#include "scene.hpp"
#include "simulate.hpp"

namespace semap::explore {

struct CoverageParams {
  double spacing = 0.05;           // m: one sample per patch this wide (the octree's resolution)
  double distance = 0.02;          // m: a point this close to the surface observes it
  double max_incidence_deg = 75;   // beams flatter than this to a surface do not observe it
  double view_spacing = 0.5;       // m: the standpoints the observable patches are seen from
  // m: patches above this (the ceiling) are left out of the coverage runs are timed on: the
  // octree's fringe band ends here, so no planner looks for them (the share of every surface,
  // ceiling too, is reported beside it).
  double max_height = 2.2;
};

struct SurfaceSamples {
  std::vector<Eigen::Vector3f> points, normals;  // world
  std::vector<std::uint8_t> observable;
  std::size_t observable_count = 0;
  std::size_t observable_in_band = 0;  // of those, at or below max_height
  double area = 0;  // m2 of the scene's surfaces
};

// Cells of `mask` (the robot fits) connected to the cell of `start`.
std::vector<std::uint8_t> reachable_cells(const simulate::FloorGrid& grid, const std::vector<std::uint8_t>& mask, const Eigen::Vector2d& start);

SurfaceSamples sample_surfaces(const simulate::Scene& scene, const simulate::RayCaster& caster, const simulate::LaserParams& laser,
                               const simulate::FloorGrid& grid, const std::vector<std::uint8_t>& reachable, const CoverageParams& params,
                               std::uint64_t seed);

struct Coverage {
  double in_band = 0;       // observed share of the observable patches up to max_height
  double all_surfaces = 0;  // the same over every observable patch, the ceiling too
};

// Observed shares of the observable samples, given registered points in the world frame.
Coverage coverage(const SurfaceSamples& samples, const std::vector<Eigen::Vector3f>& world_points, const CoverageParams& params);

}  // namespace semap::explore
