#include "plane_textures.hpp"

#include <tbb/parallel_for.h>

#include "semap/common/error.hpp"
#include "semap/common/geometry.hpp"
#include "semap/common/image.hpp"
#include "semap/common/log.hpp"
#include "semap/common/raw_scan.hpp"

namespace semap::texture {

std::size_t add_dataset_views(std::vector<PlaneTexture>& textures, const std::vector<Eigen::Vector3f>& occluders,
                              const std::filesystem::path& dataset, const std::filesystem::path& poses_path,
                              const TextureParams& params) {
  const ScanPoses poses = read_scan_poses(poses_path);
  std::size_t views = 0;
  for (std::size_t i = 0; i < poses.names.size(); ++i) {
    if (!poses.registered[i]) continue;
    const std::filesystem::path scan_path = dataset / "scans" / (poses.names[i] + ".h5");
    const RawScan raw = read_raw_scan(scan_path);
    std::vector<CameraView> scan_views(raw.images.size());
    std::vector<char> sees(raw.images.size(), 0);
    for (std::size_t j = 0; j < raw.images.size(); ++j) {
      const auto& image = raw.images[j];
      if (image.sweep < 0 || std::size_t(image.sweep) >= raw.sweeps.size())
        throw InputError(scan_path.string(), "image " + std::to_string(j) + " refers to sweep " +
                                                 std::to_string(image.sweep) + ", which the scan lacks");
      // Placed by its sweep's registered correction: a turn between sweeps is odometry, up to a
      // degree off (3.5 cm at 2 m); an image of a sweep the registration left out is not used.
      Eigen::Isometry3d correction;
      if (!poses.sweep_correction(i, image.sweep, correction)) continue;
      CameraView& view = scan_views[j];
      view.map_from_camera = poses.map_from_scan[i] * correction *
                             raw.sweeps[std::size_t(image.sweep)].base_from_sweep * image.base_from_camera;
      view.fx = image.fx, view.fy = image.fy, view.cx = image.cx, view.cy = image.cy;
      view.image.width = image.width, view.image.height = image.height;
      sees[j] = view_sees_any(textures, view, params);
    }
    // Decoding side by side; the views join the textures in image order.
    tbb::parallel_for(std::size_t(0), raw.images.size(), [&](std::size_t j) {
      if (sees[j])
        scan_views[j].image =
            decode_png(raw.images[j].png, scan_path.string() + ": /images/" + std::to_string(j) + "/png");
    });
    for (std::size_t j = 0; j < raw.images.size(); ++j) {
      if (!sees[j]) continue;
      if (scan_views[j].image.width != raw.images[j].width || scan_views[j].image.height != raw.images[j].height)
        throw InputError(scan_path.string(), "image " + std::to_string(j) + "'s PNG is not the size its header says");
      add_view(textures, scan_views[j], occluders, params);
      ++views;
    }
  }
  return views;
}

PlaneTextures blank_plane_textures(const PointCloud& cloud, const planes::PlaneSet& planes,
                                   const std::vector<char>& wanted, double offset, double cell) {
  PlaneTextures out;
  out.of_plane.assign(planes.planes.size(), -1);
  const Eigen::Vector3d up = planes.up();
  for (std::size_t f = 0; f < planes.planes.size(); ++f) {
    if (f >= wanted.size() || !wanted[f]) continue;
    PlaneFrame frame = planes.planes[f].frame(up);
    Eigen::Vector2d low = Eigen::Vector2d::Constant(1e18), high = Eigen::Vector2d::Constant(-1e18);
    for (const auto i : planes.planes[f].inliers) {
      const Eigen::Vector2d q = frame.to_plane(cloud.points[i].cast<double>());
      low = low.cwiseMin(q), high = high.cwiseMax(q);
    }
    if (low.x() > high.x()) continue;
    frame.d -= offset;  // the same (u, v), `offset` along the normal
    out.of_plane[f] = int(out.textures.size());
    out.textures.push_back(blank_texture(frame, low.array() - 0.05, high.array() + 0.05, cell));
  }
  return out;
}

std::vector<Eigen::Vector3f> off_plane_points(const PointCloud& cloud, const planes::PlaneSet& planes,
                                              const std::vector<char>& wanted) {
  std::vector<char> on_plane(cloud.size(), 0);
  for (std::size_t f = 0; f < planes.planes.size() && f < wanted.size(); ++f)
    if (wanted[f])
      for (const auto i : planes.planes[f].inliers) on_plane[i] = 1;
  std::vector<Eigen::Vector3f> points;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (!on_plane[i] && cloud.points[i].allFinite()) points.push_back(cloud.points[i]);
  return points;
}

PlaneTextures plane_textures(const PointCloud& cloud, const planes::PlaneSet& planes, const std::vector<char>& wanted,
                             const std::filesystem::path& dataset, const std::filesystem::path& poses_path,
                             const TextureParams& params, const std::vector<Eigen::Vector3f>& solids) {
  PlaneTextures out = blank_plane_textures(cloud, planes, wanted, 0.0, params.cell);
  if (out.textures.empty()) return out;
  std::vector<Eigen::Vector3f> occluders = off_plane_points(cloud, planes, wanted);
  occluders.insert(occluders.end(), solids.begin(), solids.end());
  const std::size_t views = add_dataset_views(out.textures, occluders, dataset, poses_path, params);
  log_textures(out.textures, views, params);
  return out;
}

void log_textures(const std::vector<PlaneTexture>& textures, std::size_t views, const TextureParams& params) {
  std::size_t cells = 0, seen = 0;
  for (const auto& t : textures) cells += t.weight.size(), seen += t.seen_cells();
  log().info("texture of {} planes from {} images: {} of {} cells of {:.0f} mm seen", textures.size(), views, seen,
             cells, params.cell * 1000);
}

}  // namespace semap::texture
