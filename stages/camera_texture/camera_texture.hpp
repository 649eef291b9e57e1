#pragma once
// The camera's view of a plane: its grey level and edge strength at 5 mm, from every image that
// sees it. The laser map (3 cm voxels, 1 cm range noise) holds neither the 4 mm gaps between
// same-coloured fronts nor a knob 1 cm proud of its panel; an image at 1.5 m does (a 4 mm gap is
// 1.4 pixels, a 4 cm knob 14). semap-fronts walks fronts out to the gap lines, semap-fixtures
// finds knobs as compact blobs. Pure algorithm: no I/O.
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "semap/common/geometry.hpp"
#include "semap/common/image.hpp"

namespace semap::texture {

struct CameraView {                                                   // one colour image, placed in the map
  Eigen::Isometry3d map_from_camera = Eigen::Isometry3d::Identity();  // optical frame: z forward, x right, y down
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Image image;
};

struct TextureParams {
  double cell = 0.005;                // m: the texture's resolution
  double max_range = 2.0;             // m: farther images resolve no gap (a 4 mm gap is under a pixel at 3 m)
  double max_incidence_deg = 60;      // more oblique views see the gaps' sides, not their shadows
  double occlusion_tolerance = 0.05;  // m: a map point this much nearer the camera hides the cell
  double occluder_spacing = 0.03;     // m: the map's point spacing (splat size of its points in the depth buffer)
};

// A plane's texture: cell (iu, iv) covers low + cell * [iu, iu + 1) x [iv, iv + 1) in the plane.
struct PlaneTexture {
  PlaneFrame frame;
  Eigen::Vector2d low = Eigen::Vector2d::Zero();
  double cell = 0.005;
  int nu = 0, nv = 0;
  // Row-major (iv rows): weighted edge strengths (a pixel's grey level's distance from the mean
  // of the 7 x 7 around it), weighted grey levels and their weights.
  std::vector<double> edge_sum, grey_sum, weight;
  bool seen(int iu, int iv) const { return weight[std::size_t(iv) * nu + iu] > 0; }
  double edge(int iu, int iv) const {
    const std::size_t i = std::size_t(iv) * nu + iu;
    return edge_sum[i] / weight[i];
  }
  double grey(int iu, int iv) const {
    const std::size_t i = std::size_t(iv) * nu + iu;
    return grey_sum[i] / weight[i];
  }
  std::size_t seen_cells() const;
};

// An empty texture over [low, high] of the plane (at most max_cells cells: larger planes are cut
// to their first max_cells, rows kept whole).
PlaneTexture blank_texture(const PlaneFrame& frame, const Eigen::Vector2d& low, const Eigen::Vector2d& high,
                           double cell);

// Adds one image to the textures: each cell's centre projected into the image (bilinear grey),
// where the map's points (`occluders`, map frame) do not hide it. Weighted by (1 m / range)^4:
// near images see the gaps sharpest. Deterministic for any thread count.
void add_view(std::vector<PlaneTexture>& textures, const CameraView& view,
              const std::vector<Eigen::Vector3f>& occluders, const TextureParams& params);

// Whether any texture lies in the view's field and range; reads the image's size alone, so an
// image can be judged before it is decoded.
bool view_sees_any(const std::vector<PlaneTexture>& textures, const CameraView& view, const TextureParams& params);

}  // namespace semap::texture
