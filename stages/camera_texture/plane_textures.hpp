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

// Adds every registered scan's images of a dataset to the textures, placed in the map by the poses,
// `occluders` (map frame) hiding what lies behind them; returns the images added. InputError naming
// the scan file for an image that does not fit its scan.
std::size_t add_dataset_views(std::vector<PlaneTexture>& textures, const std::vector<Eigen::Vector3f>& occluders,
                              const std::filesystem::path& dataset, const std::filesystem::path& poses,
                              const TextureParams& params);

// An empty texture of each plane with `wanted[plane]` over its inliers' extent (+5 cm), taken
// `offset` in front of the plane (the same (u, v)).
PlaneTextures blank_plane_textures(const PointCloud& cloud, const planes::PlaneSet& planes,
                                   const std::vector<char>& wanted, double offset, double cell);

// The map's points off the wanted planes (handles, objects): what can hide a plane's cells.
std::vector<Eigen::Vector3f> off_plane_points(const PointCloud& cloud, const planes::PlaneSet& planes,
                                              const std::vector<char>& wanted);

// One log line: the textures' planes, images and cells seen.
void log_textures(const std::vector<PlaneTexture>& textures, std::size_t views, const TextureParams& params);

// The texture of each plane with `wanted[plane]` (blank_plane_textures at offset 0) from every
// registered scan's images; the map's points off those planes occlude, and so do `solids` (map
// frame: the bodies of what stands before the planes, where the map's points are sparse).
PlaneTextures plane_textures(const PointCloud& cloud, const planes::PlaneSet& planes, const std::vector<char>& wanted,
                             const std::filesystem::path& dataset, const std::filesystem::path& poses,
                             const TextureParams& params, const std::vector<Eigen::Vector3f>& solids = {});

}  // namespace semap::texture
