#pragma once
// Blodow et al. V-B: door and drawer hypotheses grown from the fixtures over their front plane
// by colour. A region's colour model is the median intensity and its median absolute
// deviation (MAD); neighbours within alpha MADs join; the model is re-estimated until stable.
#include <Eigen/Core>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "plane_set.hpp"
#include "semap/common/image.hpp"
#include "semap/common/pointcloud.hpp"
#include "texture_walk.hpp"

namespace semap {
class KdTree;
}

namespace semap::fronts {

struct Params {
  double seed_radius = 0.05;   // m around a fixture's footprint (beyond its own radius)
  double grow_radius = 0.05;   // m: neighbours for the region growing
  double alpha = 2.0;          // MADs a neighbour's intensity may differ from the median
  double min_mad = 3.0;        // grey levels: floor of the MAD (uniform synthetic colour has none)
  int max_iterations = 10;     // model re-estimations
  double overlap_share = 0.1;  // of the smaller region shared: both are ambiguous
  double same_region_iou = 0.9;  // regions this alike are one hypothesis with several fixtures
};

struct Hypothesis {
  int plane = -1;
  std::vector<int> fixtures;          // handle i is i, knob j is handles + j
  std::vector<std::uint32_t> points;  // cloud indices, ascending
  double median = 0, mad = 0;         // the final colour model (grey levels)
  Eigen::Vector2d low, high;          // the rectangle in the plane's (u, v)
  std::array<Eigen::Vector3d, 4> corners;  // the rectangle in the world, counter-clockwise
  bool ambiguous = false;
  std::string why;                    // what made it ambiguous
  // Bit k: side k of the rectangle (low u, high u, low v, high v) was ended by a gap line or a
  // change of colour in the images.
  std::uint8_t texture_sides = 0;
  int sides_from_texture() const { return std::popcount(unsigned(texture_sides)); }
  double width() const { return high.x() - low.x(); }
  double height() const { return high.y() - low.y(); }
};

struct Report {
  bool used_colour = true;  // false: the cloud has no colour, regions are grown by geometry alone
  std::size_t seeds_missing = 0;  // fixtures with no front point around them
  std::size_t merged = 0;         // hypotheses merged for equal regions
  std::size_t from_texture = 0;   // rectangles whose four sides the camera's texture found
};

// Intensity (grey level 0-255) per point from its colour; a constant when there is none.
std::vector<float> intensities(const PointCloud& cloud);

// One region: grown from `seeds` (indices into `points` of the tree) over neighbours within
// params.grow_radius whose intensity is within alpha MADs of the region's median.
struct Region {
  std::vector<std::uint32_t> members;  // ascending indices into the tree's points
  double median = 0, mad = 0;
  int iterations = 0;
};
Region grow_region(const KdTree& tree, const std::vector<Eigen::Vector3f>& points, const std::vector<float>& intensity,
                   const std::vector<std::uint32_t>& seeds, const Params& params);

// With `textures`, each side of a fixture's rectangle that its plane's texture ends (a gap line,
// another colour) is taken from it, the others from the colour region, stopped at a neighbouring
// front's side the texture ended; the hypothesis' points are the plane's inside the rectangle. Fixtures whose
// rectangles agree on all four sides are one front, not ambiguous (a wide drawer's two handles).
std::vector<Hypothesis> find_fronts(const PointCloud& cloud, const planes::PlaneSet& planes,
                                    const fixtures::FixtureSet& fixtures, const Params& params, Report& report,
                                    const FrontTextures* textures = nullptr);

// The fixtures' bodies as points for the texture's depth test (texture::plane_textures' solids):
// a bar every 5 mm along its line, a knob over its face. The map's own points of a bar are sparse
// (3 cm voxels, range noise); where they miss it, its image, which parallax moves off the bar
// for a camera above or beside it, was a line in the texture that ended fronts.
std::vector<Eigen::Vector3f> fixture_bodies(const fixtures::FixtureSet& fixtures, const planes::PlaneSet& planes);

// The whole cloud cut into colour regions (each seeded at the first unassigned point): for
// clouds without planes, e.g. checking the growing on real colour noise. Label per point,
// regions ordered by their first point; labels 1.., 0 for points in regions under min_size.
std::vector<std::uint32_t> colour_regions(const PointCloud& cloud, const Params& params, std::size_t min_size, std::size_t& regions);

// The front planes with their colour points, the rectangles (green, ambiguous orange) and the
// fixtures (handles red, knobs blue), one panel per plane, 1 cm per pixel.
Image fronts_picture(const PointCloud& cloud, const planes::PlaneSet& planes, const fixtures::FixtureSet& fixtures,
                     const std::vector<Hypothesis>& hypotheses);

void write_hypotheses(H5File& file, const std::vector<Hypothesis>& hypotheses, std::size_t cloud_points, bool used_colour);
std::vector<Hypothesis> read_hypotheses(const std::filesystem::path& path);

}  // namespace semap::fronts
