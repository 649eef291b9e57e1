#include "articulation_metrics.hpp"
#include "evaluate_common.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/text.hpp"

namespace semap::evaluate {

using nlohmann::json;

namespace {

Eigen::Vector3d vec(const json& a) { return {a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>()}; }

}  // namespace

json articulation_metrics(const std::filesystem::path& articulation, const std::filesystem::path& dataset) {
  const H5File file = H5File::open_read(articulation);
  check_schema(file, "articulation");
  const auto type = file.read<std::int32_t>("/type").data;
  const auto axis = file.read<double>("/axis").data;
  const auto origin = file.read<double>("/origin").data;
  const auto range = file.read<double>("/range").data;
  const bool has_front = file.exists("/front/width");
  const auto width = has_front ? file.read<double>("/front/width").data : std::vector<double>();
  const auto height = has_front ? file.read<double>("/front/height").data : std::vector<double>();
  const auto depth = has_front ? file.read<double>("/front/depth").data : std::vector<double>();
  std::vector<double> width_cm, height_cm, depth_cm, travel_cm;
  int measured = 0;
  const std::vector<std::string> names = split(file.string_attribute("/", "names"), ',');
  const auto truth_path = dataset / "truth.json";
  const json truth = truth_json(dataset);
  static const char* kTypes[] = {"not_articulated", "rigid", "prismatic", "revolute"};
  json rows = json::array();
  int right = 0, total = 0, refused = 0;
  std::vector<double> axis_deg, hinge_cm, range_error;
  for (std::size_t i = 0; i < type.size() && i < names.size(); ++i) {
    if (names[i].rfind("interaction_", 0) != 0) continue;
    const std::size_t episode = std::stoul(names[i].substr(12));
    const json* record = nullptr;
    for (const auto& r : truth.at("interactions"))
      if (r.at("interaction").get<std::size_t>() == episode) record = &r;
    if (!record) throw InputError(articulation.string(), names[i] + " is not an interaction of " + truth_path.string());
    const json* joint = nullptr;
    const json* box = nullptr;
    for (const auto& o : truth.at("objects"))
      if (o.at("id") == record->at("front")) joint = &o.at("joint"), box = &o.at("box");
    if (!joint || joint->is_null()) throw InputError(truth_path.string(), "front " + record->at("front").get<std::string>() + " has no joint");
    const std::string true_type = joint->at("type") == "prismatic" ? "prismatic" : "revolute";
    const std::string found = type[i] >= 0 && type[i] < 4 ? kTypes[type[i]] : "unknown";
    ++total;
    json row = {{"interaction", names[i]}, {"front", record->at("front")}, {"truth", true_type}, {"found", found}, {"right", found == true_type},
                {"slipped", record->at("slipped")}};
    right += found == true_type;
    refused += found == "not_articulated";
    if (found == true_type) {
      const auto& stand = record->at("standpoint");
      const Eigen::Isometry3d world_from_base = planar_isometry(stand.at("x"), stand.at("y"), stand.at("yaw"));
      const Eigen::Vector3d a = world_from_base.linear() * Eigen::Vector3d(axis[3 * i], axis[3 * i + 1], axis[3 * i + 2]);
      const Eigen::Vector3d o = world_from_base * Eigen::Vector3d(origin[3 * i], origin[3 * i + 1], origin[3 * i + 2]);
      const Eigen::Vector3d true_axis = vec(joint->at("axis")).normalized();
      const double deg = std::acos(std::clamp(a.normalized().dot(true_axis), -1.0, 1.0)) * 180 / M_PI;
      axis_deg.push_back(deg);
      row["axis_error_deg"] = deg;
      const double opened = record->at("opened_to").get<double>();
      if (true_type == "revolute") {
        const Eigen::Vector3d off = o - vec(joint->at("origin"));
        const double cm = (off - off.dot(true_axis) * true_axis).norm() * 100;  // fitted centre to the true hinge line
        hinge_cm.push_back(cm);
        row["hinge_error_cm"] = cm;
        row["range_error_deg"] = (range[i] - opened) * 180 / M_PI;
        range_error.push_back(std::abs(range[i] - opened) * 180 / M_PI);
      } else {
        row["range_error_cm"] = (range[i] - opened) * 100;
      }
    }
    if (has_front && std::isfinite(width[i])) {
      // The front's true extents: across its opening (drawer: the box axis along the joint is
      // its depth; door: the thinnest is its thickness), height the more vertical of the others.
      const Eigen::Vector3d ext = vec(box->at("extents"));
      Eigen::Matrix3d rot;
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) rot(r, k) = box->at("rotation").at(r).at(k).get<double>();
      int along = 0;
      const Eigen::Vector3d true_axis = vec(joint->at("axis")).normalized();
      for (int k = 1; k < 3; ++k)
        if (true_type == "prismatic" ? std::abs(rot.col(k).dot(true_axis)) > std::abs(rot.col(along).dot(true_axis)) : ext[k] < ext[along]) along = k;
      const int a = (along + 1) % 3, b = (along + 2) % 3;
      const int vertical = std::abs(rot.col(a).z()) >= std::abs(rot.col(b).z()) ? a : b, across = vertical == a ? b : a;
      ++measured;
      row["width_error_cm"] = (width[i] - ext[across]) * 100;
      row["height_error_cm"] = (height[i] - ext[vertical]) * 100;
      width_cm.push_back(std::abs(width[i] - ext[across]) * 100);
      height_cm.push_back(std::abs(height[i] - ext[vertical]) * 100);
      if (true_type == "prismatic") {
        row["depth_error_cm"] = (depth[i] - ext[along]) * 100;
        depth_cm.push_back(std::abs(depth[i] - ext[along]) * 100);
        // The front planes' distance is how far the drawer came out: against that, the scans'
        // measurement itself; a box deeper than its travel stays unseen in the carcass.
        const double travel = record->at("opened_to").get<double>();
        row["travel_error_cm"] = (depth[i] - travel) * 100;
        travel_cm.push_back(std::abs(depth[i] - travel) * 100);
      }
    }
    rows.push_back(row);
  }
  return {{"interactions", total}, {"type_right", right}, {"not_articulated", refused}, {"type_wrong", total - right - refused}, {"axis_error_deg", {{"median", median(axis_deg)}, {"worst", worst(axis_deg)}}},
          {"hinge_error_cm", {{"median", median(hinge_cm)}, {"worst", worst(hinge_cm)}}},
          {"door_range_error_deg", {{"median", median(range_error)}, {"worst", worst(range_error)}}},
          {"fronts_measured", measured},
          {"width_error_cm", {{"median", median(width_cm)}, {"worst", worst(width_cm)}}},
          {"height_error_cm", {{"median", median(height_cm)}, {"worst", worst(height_cm)}}},
          {"drawer_depth_error_cm", {{"median", median(depth_cm)}, {"worst", worst(depth_cm)}}},
          {"drawer_plane_distance_error_cm", {{"median", median(travel_cm)}, {"worst", worst(travel_cm)}}}, {"rows", rows}};
}

std::string articulation_report(const json& m) {
  std::string out = fmt::format(
      "# Articulation against the simulator's truth\n\nJoint type right for {} of {} interactions ({} wrong, {} refused as not articulated); axis error {:.2f} deg median, {:.2f} deg worst; "
      "hinge position error {:.2f} cm median, {:.2f} cm worst (doors). Fronts measured from the scans before and after: {} of {}; "
      "width error {:.1f} cm median, {:.1f} cm worst; height {:.1f} / {:.1f} cm; drawer depth {:.1f} / {:.1f} cm (absolute; the front planes' distance against the drawer's travel {:.1f} / {:.1f} cm).\n\n"
      "| interaction | front | truth | found | axis error deg | hinge error cm | range error | width / height / depth error cm |\n"
      "|---|---|---|---|---|---|---|---|\n",
      m.at("type_right").get<int>(), m.at("interactions").get<int>(), m.at("type_wrong").get<int>(), m.at("not_articulated").get<int>(),
      m.at("axis_error_deg").at("median").get<double>(),
      m.at("axis_error_deg").at("worst").get<double>(), m.at("hinge_error_cm").at("median").get<double>(), m.at("hinge_error_cm").at("worst").get<double>(),
      m.at("fronts_measured").get<int>(), m.at("interactions").get<int>(), m.at("width_error_cm").at("median").get<double>(),
      m.at("width_error_cm").at("worst").get<double>(), m.at("height_error_cm").at("median").get<double>(), m.at("height_error_cm").at("worst").get<double>(),
      m.at("drawer_depth_error_cm").at("median").get<double>(), m.at("drawer_depth_error_cm").at("worst").get<double>(),
      m.at("drawer_plane_distance_error_cm").at("median").get<double>(), m.at("drawer_plane_distance_error_cm").at("worst").get<double>());
  for (const auto& r : m.at("rows")) {
    std::string range = "-";
    if (r.contains("range_error_cm")) range = fmt::format("{:.1f} cm", r.at("range_error_cm").get<double>());
    if (r.contains("range_error_deg")) range = fmt::format("{:.1f} deg", r.at("range_error_deg").get<double>());
    std::string extents = "not measured";
    if (r.contains("width_error_cm"))
      extents = fmt::format("{:.1f} / {:.1f} / {}", r.at("width_error_cm").get<double>(), r.at("height_error_cm").get<double>(),
                            r.contains("depth_error_cm") ? fmt::format("{:.1f}", r.at("depth_error_cm").get<double>()) : std::string("-"));
    out += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", r.at("interaction").get<std::string>(), r.at("front").get<std::string>(),
                       r.at("truth").get<std::string>(), r.at("found").get<std::string>(),
                       r.contains("axis_error_deg") ? fmt::format("{:.2f}", r.at("axis_error_deg").get<double>()) : "-",
                       r.contains("hinge_error_cm") ? fmt::format("{:.2f}", r.at("hinge_error_cm").get<double>()) : "-", range, extents);
  }
  return out;
}

}  // namespace semap::evaluate
