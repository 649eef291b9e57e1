#pragma once
// The surfaces artifact (surfaces.h5): semap-surfaces writes it; semap-map and semap-evaluate
// read it. Surfaces in the frame the scans' poses put them in (or one cloud's own frame), their
// hulls in the horizontal frame's (e0, e1) at their height.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "surfaces.hpp"

namespace semap {
class H5File;
}

namespace semap::surfaces {

struct StoredSurface {
  double height = 0, area = 0, hull_area = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  std::vector<Eigen::Vector2d> hull;   // (e0, e1), counter-clockwise
  std::int64_t points = 0;             // points it was found with (after thinning)
  std::vector<int> scans;              // indices into scan_names
  std::vector<std::uint32_t> indices;  // into the single cloud (mode "cloud"), else empty
};

struct SurfaceFile {
  Frame frame;
  bool single_cloud = false;  // surfaces of one cloud in its own frame, not of scans in a map frame
  std::vector<std::string> scan_names;
  std::vector<StoredSurface> surfaces;
  // A hull corner in the surfaces' frame (3D, at the surface's height).
  Eigen::Vector3d corner(const StoredSurface& s, const Eigen::Vector2d& q) const { return q.x() * frame.e0 + q.y() * frame.e1 + s.height * frame.up; }
};

// What the stage found, as the file keeps it (indices only for a single cloud).
SurfaceFile stored_surfaces(const std::vector<Surface>& surfaces, const Frame& frame, bool single_cloud, std::vector<std::string> scan_names);
void write_surface_file(H5File& file, const SurfaceFile& stored);
// InputError naming the file when it is no surfaces artifact or its offsets do not fit.
SurfaceFile read_surface_file(const std::filesystem::path& path);

}  // namespace semap::surfaces
