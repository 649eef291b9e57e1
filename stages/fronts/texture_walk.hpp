#pragma once
// A front's rectangle walked out in its plane's camera texture from its fixture to the first gap
// line or change of colour on each side: the laser map does not hold the 4 mm gaps between
// same-coloured fronts, the images do. Pure algorithm: no I/O.
#include <Eigen/Core>
#include <array>

#include "camera_texture.hpp"
#include "plane_textures.hpp"

namespace semap::fronts {

using texture::PlaneTexture;

struct WalkParams {
  double min_step = 3;          // grey levels: the least edge strength that ends a front (gap line or other colour)
  double noise_factor = 3;      // ... or this many times the front's own edge strength (texture, noise), if more
  double handle_margin = 0.02;  // m beyond the fixture's footprint where the walk starts
  double max_unseen = 0.03;     // m of unseen cells in a row that end a walk without an edge
};

struct TextureRectangle {
  Eigen::Vector2d low, high;  // in the plane's (u, v)
  // Per side (low u, high u, low v, high v): ended by a gap line or colour change (else by the
  // texture's end or unseen cells).
  std::array<bool, 4> found{};
};

// The front around a fixture's footprint (segment a-b in the plane, radius): from the footprint
// outwards, left and right along a band of rows, then down and up along the columns found, then
// left and right again along the front's height; each side ends at the first cell whose edge
// strength (the band's median) exceeds the threshold. False when the texture does not see the
// footprint's surroundings.
bool front_rectangle(const PlaneTexture& texture, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius,
                     const WalkParams& params, TextureRectangle& out);

// The front planes' textures, for find_fronts.
struct FrontTextures {
  texture::PlaneTextures planes;
  WalkParams walk;
};

}  // namespace semap::fronts
