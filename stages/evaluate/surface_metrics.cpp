#include "surface_metrics.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "evaluate_common.hpp"
#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/geometry.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/raw_scan.hpp"
#include "surface_file.hpp"

namespace semap::evaluate {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr double kCell = 0.02;            // m: the overlap grid
constexpr double kHeightTolerance = 0.05;  // m: a surface at another height is another surface

struct Found {
  double height = 0, area = 0;
  std::vector<Eigen::Vector2d> hull;  // world x, y
  std::vector<std::uint32_t> indices;
  std::size_t scans = 0;
};

std::vector<Found> read_surfaces(const fs::path& path, const Eigen::Isometry3d& world_from_map) {
  const auto stored = surfaces::read_surface_file(path);
  std::vector<Found> out;
  for (const auto& s : stored.surfaces) {
    Found f;
    f.height = s.height + world_from_map.translation().dot(stored.frame.up);
    f.area = s.area;
    f.scans = s.scans.size();
    for (const auto& q : s.hull) f.hull.push_back((world_from_map * stored.corner(s, q)).head<2>());
    f.indices = s.indices;
    out.push_back(std::move(f));
  }
  return out;
}

bool inside_polygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const auto &a = polygon[i], &b = polygon[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) inside = !inside;
  }
  return inside;
}

std::set<std::pair<int, int>> cells_of(const std::vector<Eigen::Vector2d>& polygon) {
  std::set<std::pair<int, int>> cells;
  if (polygon.size() < 3) return cells;
  Eigen::AlignedBox2d box;
  for (const auto& q : polygon) box.extend(q);
  for (int x = int(std::floor(box.min().x() / kCell)); x <= int(std::floor(box.max().x() / kCell)); ++x)
    for (int y = int(std::floor(box.min().y() / kCell)); y <= int(std::floor(box.max().y() / kCell)); ++y)
      if (inside_polygon(polygon, {(x + 0.5) * kCell, (y + 0.5) * kCell})) cells.insert({x, y});
  return cells;
}

std::size_t common(const std::set<std::pair<int, int>>& a, const std::set<std::pair<int, int>>& b) {
  std::size_t n = 0;
  for (const auto& c : a) n += b.count(c);
  return n;
}

// How many laser points of each scan hit each truth surface's top face (the object the
// simulator says they hit, within 2 cm of its height, inside its polygon, the laser above it): what the sensor gave
// the per-scan rules to work with. [surface][scan].
std::vector<std::vector<std::size_t>> top_face_points(const fs::path& dataset, const json& truth,
                                                      const std::vector<std::vector<Eigen::Vector2d>>& polygons) {
  std::map<std::string, int> object_index;
  for (std::size_t i = 0; i < truth.at("objects").size(); ++i) object_index[truth.at("objects")[i].at("id").get<std::string>()] = int(i);
  const auto& surfaces = truth.at("surfaces");
  std::vector<int> object_of;
  for (const auto& t : surfaces) {
    const auto it = object_index.find(t.at("object").get<std::string>());
    object_of.push_back(it == object_index.end() ? -2 : it->second);
  }
  std::vector<std::vector<std::size_t>> counts(surfaces.size());
  for (const auto& pose : truth.at("scan_poses")) {
    const fs::path raw_path = dataset / pose.at("raw").get<std::string>();
    const fs::path truth_path = dataset / "truth" / raw_path.filename();
    const RawScan raw = read_raw_scan(raw_path, false);
    const H5File scan_truth = H5File::open_read(truth_path);
    check_schema(scan_truth, "scan_truth");
    const auto true_pose = scan_truth.read<double>("/true_pose").data;
    const Eigen::Isometry3d world_from_scan = planar_isometry(true_pose.at(0), true_pose.at(1), true_pose.at(2));
    std::vector<std::size_t> scan_counts(surfaces.size(), 0);
    for (std::size_t k = 0; k < raw.sweeps.size(); ++k) {
      const std::string group = "/sweeps/" + std::to_string(k);
      const auto objects = scan_truth.read<std::int32_t>(group + "/object").data;
      if (objects.size() != raw.sweeps[k].points.size()) throw InputError(truth_path.string(), group + "/object does not match the scan's points");
      const auto sweep = scan_truth.read<double>(group + "/true_base_from_sweep").data;
      const Eigen::Isometry3d world_from_sweep = world_from_scan * rigid_from_row_major(sweep, truth_path.string() + " " + group);
      const double laser_height = (world_from_sweep * raw.sweeps[k].sensor_origin.cast<double>()).z();
      for (std::size_t i = 0; i < objects.size(); ++i)
        for (std::size_t t = 0; t < surfaces.size(); ++t) {
          // From below the laser hits the board's underside, not its top.
          if (objects[i] != object_of[t] || laser_height <= surfaces[t].at("height").get<double>()) continue;
          const Eigen::Vector3d q = world_from_sweep * raw.sweeps[k].points[i].cast<double>();
          if (std::abs(q.z() - surfaces[t].at("height").get<double>()) <= 0.02 && inside_polygon(polygons[t], q.head<2>())) ++scan_counts[t];
        }
    }
    for (std::size_t t = 0; t < surfaces.size(); ++t) counts[t].push_back(scan_counts[t]);
  }
  return counts;
}

}  // namespace

std::vector<std::size_t> object_points_all_scans(const fs::path& dataset) {
  const json truth = truth_json(dataset);
  std::vector<std::size_t> counts(truth.at("objects").size(), 0);
  for (const auto& pose : truth.at("scan_poses")) {
    const fs::path truth_path = dataset / "truth" / fs::path(pose.at("raw").get<std::string>()).filename();
    const H5File scan_truth = H5File::open_read(truth_path);
    check_schema(scan_truth, "scan_truth");
    for (std::size_t k = 0; scan_truth.exists("/sweeps/" + std::to_string(k) + "/object"); ++k)
      for (const std::int32_t o : scan_truth.read<std::int32_t>("/sweeps/" + std::to_string(k) + "/object").data)
        if (o >= 0 && std::size_t(o) < counts.size()) ++counts[std::size_t(o)];
  }
  return counts;
}

std::map<std::string, std::size_t> top_face_points_best_scan(const fs::path& dataset) {
  std::ifstream in(dataset / "truth.json");
  if (!in) throw InputError((dataset / "truth.json").string(), "cannot be read");
  const json truth = json::parse(in, nullptr, false);
  if (truth.is_discarded() || !truth.contains("surfaces")) throw InputError((dataset / "truth.json").string(), "has no surfaces");
  std::vector<std::vector<Eigen::Vector2d>> polygons;
  for (const auto& t : truth.at("surfaces")) {
    polygons.emplace_back();
    for (const auto& q : t.at("polygon")) polygons.back().emplace_back(q.at(0).get<double>(), q.at(1).get<double>());
  }
  const auto counts = top_face_points(dataset, truth, polygons);
  std::map<std::string, std::size_t> best;
  for (std::size_t t = 0; t < counts.size(); ++t) {
    std::size_t most = 0;
    for (const auto c : counts[t]) most = std::max(most, c);
    best[truth.at("surfaces")[t].at("object").get<std::string>()] = most;
  }
  return best;
}

json surface_metrics(const fs::path& surfaces, const fs::path& poses, const fs::path& dataset) {
  const Eigen::Isometry3d world_from = world_from_map(poses, dataset);
  const auto found = read_surfaces(surfaces, world_from);
  std::ifstream in(dataset / "truth.json");
  if (!in) throw InputError((dataset / "truth.json").string(), "cannot be read");
  const json truth = json::parse(in, nullptr, false);
  if (truth.is_discarded() || !truth.contains("surfaces")) throw InputError((dataset / "truth.json").string(), "has no surfaces");
  std::vector<std::set<std::pair<int, int>>> found_cells;
  for (const auto& f : found) found_cells.push_back(cells_of(f.hull));
  std::vector<int> true_matches(found.size(), 0);
  std::vector<std::vector<Eigen::Vector2d>> polygons;
  for (const auto& t : truth.at("surfaces")) {
    polygons.emplace_back();
    for (const auto& q : t.at("polygon")) polygons.back().emplace_back(q.at(0).get<double>(), q.at(1).get<double>());
  }
  const auto top_points = top_face_points(dataset, truth, polygons);
  json rows = json::array();
  for (std::size_t t_index = 0; t_index < polygons.size(); ++t_index) {
    const auto& t = truth.at("surfaces")[t_index];
    const auto& polygon = polygons[t_index];
    const auto cells = cells_of(polygon);
    const double height = t.at("height").get<double>();
    json row = {{"object", t.at("object")}, {"type", t.at("type")}, {"height", height}, {"area_m2", t.at("area")}};
    std::size_t total = 0, best_scan = 0;
    for (const auto c : top_points[t_index]) total += c, best_scan = std::max(best_scan, c);
    row["top_points"] = total;
    row["top_points_best_scan"] = best_scan;
    std::set<std::pair<int, int>> covered;
    int pieces = 0, best = -1;
    std::size_t best_overlap = 0;
    for (std::size_t k = 0; k < found.size(); ++k) {
      if (std::abs(found[k].height - height) > kHeightTolerance) continue;
      const std::size_t overlap = common(cells, found_cells[k]);
      if (overlap == 0) continue;
      if (double(overlap) >= 0.5 * double(found_cells[k].size())) ++true_matches[k];
      if (double(overlap) >= 0.1 * double(cells.size())) ++pieces;
      for (const auto& c : found_cells[k])
        if (cells.count(c)) covered.insert(c);
      if (overlap > best_overlap) best_overlap = overlap, best = int(k);
    }
    const double share = cells.empty() ? 0 : double(covered.size()) / double(cells.size());
    row["covered_share"] = share;
    row["found"] = share >= 0.5;
    row["pieces"] = pieces;
    if (best >= 0) {
      const double uni = double(cells.size() + found_cells[std::size_t(best)].size() - best_overlap);
      row["surface"] = best;
      row["iou"] = uni > 0 ? double(best_overlap) / uni : 0.0;
      row["height_error_cm"] = 100 * (found[std::size_t(best)].height - height);
      row["scans"] = found[std::size_t(best)].scans;
    }
    rows.push_back(row);
  }
  // One piece: a single surface covers it and covers no other truth surface.
  for (auto& row : rows) {
    row["one_piece"] = false;
    if (!row.at("found").get<bool>() || row.at("pieces").get<int>() != 1) continue;
    row["one_piece"] = true_matches[std::size_t(row.at("surface").get<int>())] <= 1;
  }
  int false_surfaces = 0;
  for (std::size_t k = 0; k < found.size(); ++k) false_surfaces += true_matches[k] == 0;
  // The target over the surfaces the sensor gave enough to: 0.05 m2 or more, and one scan
  // with 500 points on the top face (Trevor et al.'s per-scan bar) in the reachable band.
  int found_count = 0, one_piece = 0, observable = 0, observable_met = 0;
  for (auto& row : rows) {
    found_count += row.at("found").get<bool>(), one_piece += row.at("one_piece").get<bool>();
    const double h = row.at("height").get<double>();
    const bool seen = row.at("area_m2").get<double>() >= 0.05 && row.at("top_points_best_scan").get<std::size_t>() >= kObservableTopPoints && h >= 0.3 &&
                      h <= 2.2;
    row["observable"] = seen;
    observable += seen;
    observable_met += seen && row.at("one_piece").get<bool>() && std::abs(row.at("height_error_cm").get<double>()) <= 1.0;
  }
  return {{"kind", "surfaces"}, {"truth_surfaces", rows.size()}, {"found", found_count}, {"one_piece", one_piece},
          {"observable", observable}, {"observable_one_piece_within_1cm", observable_met},
          {"surfaces", found.size()}, {"false_surfaces", false_surfaces}, {"precision", found.empty() ? json() : json(1.0 - double(false_surfaces) / double(found.size()))},
          {"recall", rows.empty() ? json() : json(double(found_count) / double(rows.size()))}, {"per_truth_surface", rows}};
}

json labelled_surface_metrics(const fs::path& surfaces, const fs::path& cloud_path) {
  const auto found = read_surfaces(surfaces, Eigen::Isometry3d::Identity());
  const PointCloud cloud = read_pcd(cloud_path);
  if (!cloud.has_labels()) throw InputError(cloud_path.string(), "has no label field");
  // mOSD: 0 invalid, 1-9 the supporting table, the rest objects.
  std::vector<char> table(cloud.size(), 0), valid(cloud.size(), 0), detected(cloud.size(), 0);
  std::size_t table_points = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    valid[i] = cloud.labels[i] != 0 && cloud.points[i].allFinite();
    table[i] = valid[i] && cloud.labels[i] >= 1 && cloud.labels[i] <= 9;
    table_points += table[i];
  }
  // The surface the table's labels overlap most is the table (not the largest: a wall or the
  // floor can be larger); a table in pieces is reported as split, each piece holding at least
  // 5 % of the table's points.
  std::vector<std::size_t> on_table(found.size(), 0);
  for (std::size_t k = 0; k < found.size(); ++k)
    for (auto i : found[k].indices) {
      if (i >= cloud.size()) throw InputError(surfaces.string(), "a point index is beyond " + cloud_path.filename().string());
      on_table[k] += table[i];
    }
  std::size_t best = 0, pieces = 0;
  for (std::size_t k = 0; k < found.size(); ++k) {
    if (on_table[k] > on_table[best]) best = k;
    pieces += table_points > 0 && double(on_table[k]) >= 0.05 * double(table_points);
  }
  if (!found.empty())
    for (auto i : found[best].indices) detected[i] = valid[i];
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) both += table[i] && detected[i], either += table[i] || detected[i];
  return {{"kind", "labelled_surface"},
          {"cloud", cloud_path.filename().string()},
          {"surfaces", found.size()},
          {"table_points", table_points},
          {"detected_points", found.empty() ? 0 : found[best].indices.size()},
          {"iou", either ? double(both) / double(either) : 0.0},
          {"table_pieces", pieces},
          {"split", pieces > 1}};
}

std::string surface_report(const json& m) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(2);
  if (m.at("kind") == "labelled_surface") {
    out << "# The surface the table's labels overlap most against the points labelled table\n\n"
        << m.at("cloud").get<std::string>() << ": IoU " << m.at("iou").get<double>() << " (" << m.at("detected_points")
        << " points detected, " << m.at("table_points") << " labelled table)"
        << (m.at("split").get<bool>()
                ? "; the table is split into " + std::to_string(m.at("table_pieces").get<int>()) + " surfaces"
                : "")
        << "\n";
    return out.str();
  }
  out << "# Horizontal surfaces against the simulator's truth\n\n" << m.at("found") << " of " << m.at("truth_surfaces") << " truth surfaces found ("
      << m.at("one_piece") << " in one piece), " << m.at("surfaces") << " surfaces, " << m.at("false_surfaces") << " on no truth surface. "
      << "Observable (0.05 m2 or more, 0.3 to 2.2 m high, one scan with 500 laser points on its top face): " << m.at("observable")
      << ", of them " << m.at("observable_one_piece_within_1cm") << " found in one piece with the height within 1 cm.\n\n"
      << "| truth surface | type | height m | area m2 | top-face points (best scan) | covered | pieces | one piece | IoU | height error cm | scans |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : m.at("per_truth_surface")) {
    out << "| " << r.at("object").get<std::string>() << " | " << r.at("type").get<std::string>() << " | " << r.at("height").get<double>() << " | "
        << r.at("area_m2").get<double>() << " | " << r.at("top_points") << " (" << r.at("top_points_best_scan") << ") | "
        << r.at("covered_share").get<double>() << " | " << r.at("pieces") << " | "
        << (r.at("one_piece").get<bool>() ? "yes" : "no") << " | ";
    if (r.contains("iou"))
      out << r.at("iou").get<double>() << " | " << r.at("height_error_cm").get<double>() << " | " << r.at("scans") << " |\n";
    else
      out << "- | - | - |\n";
  }
  return out.str();
}

}  // namespace semap::evaluate
