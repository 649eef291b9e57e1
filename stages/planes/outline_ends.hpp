#pragma once
// Where a horizontal surface's outline ends along one of the room's directions (semap-planes):
// on its top face where the measured density halves, and past that at a face that ends it. A
// laser above a counter sees its top at a grazing angle towards the edges, and in a corner the
// normals tilt towards the wall, so the top's own points thin out a few centimetres before the
// edge; the faces there are seen nearly head on.
#include <Eigen/Core>

#include <algorithm>
#include <utility>
#include <vector>

#include "plane_set.hpp"
#include "semap/common/pointcloud.hpp"

namespace semap::planes {

// Where a surface ends along one direction: where its points' density has fallen to half its
// level inside. `along` holds the points' coordinates and the measured points each stands for.
// Returns {low end, high end}.
std::pair<double, double> half_density_ends(std::vector<std::pair<double, double>> along);

// One end of a horizontal surface: its top at `height` along `up` ends at `end` along
// `direction` (outward: +1 past the high end, -1 past the low one); `across` is its extent
// along `other`, the other horizontal direction.
struct SurfaceEnd {
  Eigen::Vector3d up, direction, other;
  double height = 0, end = 0, outward = 1;
  std::pair<double, double> across;
};

// Its own edge face: points from 5 mm to `depth` below the top, facing out across the end, a
// few centimetres in or out of it, along half the edge at least (a counter's front). Their
// weighted median offset along `direction`, or NaN.
double edge_face_end(const PointCloud& cloud, const SurfaceEnd& at, double depth);

// A vertical plane of `planes` that rises above the top and faces back in across the end (a
// wall, the side of a tall block beside it), along half the edge at least, within 20 cm past
// the end, which the top's points within `band` of its height (whatever their normals) reach
// without a gap. Its offset along `direction`, or NaN.
double wall_face_end(const PointCloud& cloud, const SurfaceEnd& at, const std::vector<Plane>& planes, double band);

}  // namespace semap::planes
