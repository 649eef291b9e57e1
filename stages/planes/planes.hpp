#pragma once
// Blodow et al. V-A: the room's main directions from the normals, planes only along them, and
// their labels (floor, ceiling, walls, counter tops, tables, shelves, fronts).
#include <cstdint>
#include <string>
#include <vector>

#include "plane_set.hpp"
#include "semap/common/pointcloud.hpp"

namespace semap::planes {

struct Params {
  int axis_iterations = 1000;       // RANSAC on the normal sphere, per axis
  double axis_angle_deg = 5;        // a normal votes for an axis within this angle
  double plane_angle_eps = 0.025;   // rad: a plane's normal may tilt this far from its axis
  double point_normal_deg = 25;     // a point is a candidate for an axis within this angle
  double distance = 0.025;          // m: inlier distance to the plane
  double outline_band = 0.005;      // m: a horizontal surface's outline from points this close to it (its top face)
  bool half_density_ends = true;    // and its ends where the face's density halves, not at its extreme points
  double edge_face_depth = 0.03;    // m: or at the edge face seen this far below its top (0: never)
  std::size_t min_inliers = 500;    // a plane needs this many before clustering
  double cluster_tolerance = 0.10;  // m: connected parts of a plane
  std::size_t min_cluster = 500;    // points per connected part
  double min_fill = 0.25;           // share of the hull covered by cluster_tolerance cells
  // A part parallel to a found surface, within scatter_reach of it, mostly over its outline and
  // of under scatter_density times its measured points per m^2 is that surface's range noise
  // (grazing beams), not a surface: its points stay free. 0: off.
  double scatter_reach = 0.10;      // m
  double scatter_density = 0.25;    // share of the surface's density
  double min_floor_area = 1.0;      // m^2: floor and ceiling are at least this large
  double wall_ceiling_gap = 0.25;   // m: a wall reaches this close to the ceiling
  double counter_front_gap = 0.15;  // m: a counter top has a front's top edge this close below it
  double table_min_height = 0.5, table_max_height = 1.0;  // m above the floor
  // A camera's cloud in its own frame: up is the largest plane's normal turned towards the sensor
  // (a table or a floor seen from above), and with no floor in view an upward plane of
  // table_min_area is a table (there is no height to tell it from a counter or a shelf).
  bool estimate_up = false;
  double table_min_area = 0.2;  // m^2
};

struct Report {
  std::size_t points = 0, with_normal = 0;
  std::size_t candidate_planes = 0;  // windows with enough inliers before clustering
  std::size_t small_parts = 0;       // connected parts dropped for size
  std::size_t sparse_parts = 0;      // dropped for filling too little of their outline
  std::size_t scatter_parts = 0;     // dropped as a surface's range noise beside it
  bool found_floor = false, found_ceiling = false;
  std::vector<int> face_ends;        // per plane: of a horizontal surface's four ends, those at a face (its edge's, a wall's)
};

// The cloud must have normals (see preprocess::estimate_normals); points with NaN normals
// take part in no plane. `seed` drives the axis RANSAC.
PlaneSet find_planes(const PointCloud& cloud, const Params& params, std::uint64_t seed, Report& report);

// Main directions alone: columns two horizontal directions and up (the axis nearest +z,
// pointing up), right-handed.
Eigen::Matrix3d main_axes(const PointCloud& cloud, const Params& params, std::uint64_t seed);

}  // namespace semap::planes
