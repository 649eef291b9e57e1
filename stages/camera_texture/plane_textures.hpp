#pragma once
// The camera's textures of chosen planes of a registered map, from a dataset's colour images
// placed by the registered poses.
#include <filesystem>
#include <vector>

#include "camera_texture.hpp"
#include "plane_set.hpp"
#include "semap/common/pointcloud.hpp"

namespace semap::texture {

struct PlaneTextures {
  std::vector<int> of_plane;  // per plane: its texture, or -1
  std::vector<PlaneTexture> textures;
  const PlaneTexture* of(std::size_t plane) const {
    return plane < of_plane.size() && of_plane[plane] >= 0 ? &textures[std::size_t(of_plane[plane])] : nullptr;
  }
};

// The texture of each plane with `wanted[plane]` over its inliers' extent (+5 cm), from every
// registered scan's images; the map's points off those planes (handles, objects) occlude.
// InputError naming the scan file for an image that does not fit its scan.
PlaneTextures plane_textures(const PointCloud& cloud, const planes::PlaneSet& planes, const std::vector<char>& wanted,
                             const std::filesystem::path& dataset, const std::filesystem::path& poses,
                             const TextureParams& params);

}  // namespace semap::texture
