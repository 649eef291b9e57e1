#include "plane_set.hpp"

#include <array>
#include <cmath>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"

namespace semap::planes {
namespace {

constexpr std::array<const char*, 8> kLabelNames = {"floor", "ceiling", "wall", "counter_top", "table", "shelf", "underside", "front"};


}  // namespace

std::string to_string(Label label) { return kLabelNames[std::size_t(label)]; }

Label parse_label(const std::string& name) {
  for (std::size_t i = 0; i < kLabelNames.size(); ++i)
    if (name == kLabelNames[i]) return Label(i);
  throw InputError(name, "not a plane label (floor, ceiling, wall, counter_top, table, shelf, underside, front)");
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> room_directions(const Eigen::Matrix3d& axes, const std::vector<Plane>& planes) {
  const Eigen::Vector3d e0 = axes.col(0), e1 = axes.col(1);
  double c = 0, s = 0;
  for (const auto& p : planes) {
    if (p.label != Label::Wall) continue;
    const Eigen::Vector3d n = p.coefficients.head<3>();
    const double angle = std::atan2(n.dot(e1), n.dot(e0)), weight = double(p.inliers.size());
    c += weight * std::cos(4 * angle), s += weight * std::sin(4 * angle);
  }
  if (c == 0 && s == 0) return {e0, e1};
  const double turn = std::atan2(s, c) / 4;
  return {std::cos(turn) * e0 + std::sin(turn) * e1, std::cos(turn) * e1 - std::sin(turn) * e0};
}

std::vector<int> PlaneSet::with_label(Label label) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < planes.size(); ++i)
    if (planes[i].label == label) out.push_back(int(i));
  return out;
}

void write_plane_set(H5File& file, const PlaneSet& set) {
  const std::size_t k = set.planes.size();
  std::vector<double> axes(9), coefficients, area, centroid, hull;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) axes[std::size_t(r * 3 + c)] = set.axes(r, c);
  std::vector<std::int32_t> axis, label;
  std::vector<std::uint32_t> inliers;
  std::vector<std::int64_t> inlier_offsets{0}, hull_offsets{0};
  for (const auto& p : set.planes) {
    for (int i = 0; i < 4; ++i) coefficients.push_back(p.coefficients[i]);
    axis.push_back(p.axis);
    label.push_back(std::int32_t(p.label));
    area.push_back(p.area);
    for (int i = 0; i < 3; ++i) centroid.push_back(p.centroid[i]);
    inliers.insert(inliers.end(), p.inliers.begin(), p.inliers.end());
    inlier_offsets.push_back(std::int64_t(inliers.size()));
    const PlaneFrame frame = p.frame(set.up());
    for (const auto& q : p.hull) {
      const Eigen::Vector3d w = frame.from_plane(q);
      hull.insert(hull.end(), {w.x(), w.y(), w.z()});
    }
    hull_offsets.push_back(std::int64_t(hull.size() / 3));
  }
  file.write("/axes", axes, {3, 3});
  file.write("/coefficients", coefficients, {k, 4});
  file.write("/axis", axis, {k});
  file.write("/label", label, {k});
  file.write("/area", area, {k});
  file.write("/centroid", centroid, {k, 3});
  file.write("/inliers", inliers, {inliers.size()});
  file.write("/inlier_offsets", inlier_offsets, {k + 1});
  file.write("/hull", hull, {hull.size() / 3, 3});
  file.write("/hull_offsets", hull_offsets, {k + 1});
  std::string names;
  for (const char* n : kLabelNames) names += (names.empty() ? "" : ",") + std::string(n);
  file.set_attribute("/label", "names", names);
  file.set_attribute("/", "cloud_points", std::int64_t(set.cloud_points));
  file.set_attribute("/", "normals_estimated", std::int64_t(set.normals_estimated));
}

PlaneSet read_plane_set(const std::filesystem::path& path) {
  const H5File file = H5File::open_read(path);
  check_schema(file, "planes");
  PlaneSet set;
  const auto axes = file.read<double>("/axes").data;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) set.axes(r, c) = axes[std::size_t(r * 3 + c)];
  set.cloud_points = std::size_t(file.integer_attribute("/", "cloud_points"));
  set.normals_estimated = file.integer_attribute("/", "normals_estimated") != 0;
  const auto coefficients = file.read<double>("/coefficients").data;
  const auto axis = file.read<std::int32_t>("/axis").data;
  const auto label = file.read<std::int32_t>("/label").data;
  const auto area = file.read<double>("/area").data;
  const auto centroid = file.read<double>("/centroid").data;
  const auto inliers = file.read<std::uint32_t>("/inliers").data;
  const auto inlier_offsets = file.read<std::int64_t>("/inlier_offsets").data;
  const auto hull = file.read<double>("/hull").data;
  const auto hull_offsets = file.read<std::int64_t>("/hull_offsets").data;
  const std::size_t k = axis.size();
  auto bad = [&](const std::string& what) { throw InputError(path.string(), what); };
  if (inlier_offsets.size() != k + 1 || hull_offsets.size() != k + 1) bad("offsets do not match the number of planes");
  if (inlier_offsets.back() != std::int64_t(inliers.size()) || hull_offsets.back() != std::int64_t(hull.size() / 3))
    bad("the last offset does not match the list it indexes");
  for (std::size_t i = 0; i < k; ++i) {
    Plane p;
    p.coefficients = Eigen::Vector4d(coefficients[4 * i], coefficients[4 * i + 1], coefficients[4 * i + 2], coefficients[4 * i + 3]);
    if (!(p.coefficients.head<3>().norm() > 0.5)) bad("plane " + std::to_string(i) + " has no valid normal");
    p.axis = axis[i];
    if (label[i] < 0 || label[i] >= std::int32_t(kLabelNames.size())) bad("plane " + std::to_string(i) + " has an unknown label");
    p.label = Label(label[i]);
    p.area = area[i];
    p.centroid = Eigen::Vector3d(centroid[3 * i], centroid[3 * i + 1], centroid[3 * i + 2]);
    if (inlier_offsets[i] > inlier_offsets[i + 1] || hull_offsets[i] > hull_offsets[i + 1]) bad("offsets are not ascending");
    p.inliers.assign(inliers.begin() + inlier_offsets[i], inliers.begin() + inlier_offsets[i + 1]);
    for (auto index : p.inliers)
      if (index >= set.cloud_points) bad("plane " + std::to_string(i) + " has an inlier index beyond the cloud");
    const PlaneFrame frame = p.frame(set.up());
    for (auto h = hull_offsets[i]; h < hull_offsets[i + 1]; ++h)
      p.hull.push_back(frame.to_plane(Eigen::Vector3d(hull[std::size_t(3 * h)], hull[std::size_t(3 * h + 1)], hull[std::size_t(3 * h + 2)])));
    set.planes.push_back(std::move(p));
  }
  return set;
}

}  // namespace semap::planes
