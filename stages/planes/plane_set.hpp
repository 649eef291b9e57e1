#pragma once
// The planes artifact in memory and on disk (HDF5, docs/artifacts.md `planes`): read by
// fixtures, fronts and evaluate, written by semap-planes.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "semap/common/geometry.hpp"

namespace semap {
class H5File;
}

namespace semap::planes {

enum class Label { Floor, Ceiling, Wall, CounterTop, Table, Shelf, Underside, Front };
std::string to_string(Label label);
Label parse_label(const std::string& name);  // InputError naming the label when unknown

struct Plane {
  Eigen::Vector4d coefficients;            // n.p + d = 0, unit n facing the side the sensors saw
  int axis = 0;                            // the main axis it lies along (index into axes)
  Label label = Label::Front;
  std::vector<std::uint32_t> inliers;      // indices into the cloud, ascending
  std::vector<Eigen::Vector2d> hull;       // convex, counter-clockwise in frame(up)'s (u, v)
  double area = 0;                         // of the hull, m^2
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  PlaneFrame frame(const Eigen::Vector3d& up) const { return PlaneFrame(coefficients, up); }
  bool horizontal() const { return label == Label::Floor || label == Label::Ceiling || label == Label::CounterTop ||
                                   label == Label::Table || label == Label::Shelf || label == Label::Underside; }
};

// The room's horizontal main directions: the axes' two horizontal columns turned to fit the
// walls' fitted normals. The axes from the normal sphere are a few tenths of a degree off (the
// walls' own normals are within hundredths), which adds 2 cm to a 2.5 m counter's depth. Walls
// vote by their inliers with four-fold symmetry (a wall and its perpendicular one agree).
std::pair<Eigen::Vector3d, Eigen::Vector3d> room_directions(const Eigen::Matrix3d& axes, const std::vector<Plane>& planes);

struct PlaneSet {
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: two horizontal main directions, then up
  std::size_t cloud_points = 0;                        // size of the cloud the indices refer to
  bool normals_estimated = false;                      // the cloud had none: the stage estimated them
  std::vector<Plane> planes;
  Eigen::Vector3d up() const { return axes.col(2); }
  std::vector<int> with_label(Label label) const;
  // The room's horizontal main directions, the axes refined by the walls (room_directions).
  std::pair<Eigen::Vector3d, Eigen::Vector3d> room_directions() const { return planes::room_directions(axes, planes); }
};

void write_plane_set(H5File& file, const PlaneSet& set);
// InputError naming the file when it is not a planes artifact or is inconsistent.
PlaneSet read_plane_set(const std::filesystem::path& path);

}  // namespace semap::planes
