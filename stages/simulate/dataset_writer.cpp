#include "dataset_writer.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "box_grid.hpp"
#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/image.hpp"
#include "semap/common/raw_scan.hpp"

namespace semap::simulate {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

RawScan raw_scan_of(const SimulatedScan& scan, const ScanParams& params, int index) {
  RawScan raw;
  raw.index = index;
  raw.odometry_x = scan.odometry.x;
  raw.odometry_y = scan.odometry.y;
  raw.odometry_yaw = scan.odometry.yaw;
  for (std::size_t k = 0; k < scan.sweeps.size(); ++k)
    raw.sweeps.push_back({scan.sweeps[k].points, scan.sweeps[k].sensor_origin, scan.base_from_sweep[k]});
  const auto& cam = params.camera;
  raw.images.resize(scan.images.size());
  // PNG encoding is the slow part and independent per image; HDF5 writes stay sequential.
  tbb::parallel_for(std::size_t(0), scan.images.size(), [&](std::size_t j) {
    const SimulatedImage& image = scan.images[j];
    RawImage& out = raw.images[j];
    out.sweep = image.sweep;
    out.width = cam.width;
    out.height = cam.height;
    out.fx = cam.fx;
    out.fy = cam.fy;
    out.cx = cam.cx;
    out.cy = cam.cy;
    out.base_from_camera = image.base_from_camera;
    out.png = encode_png(Image{cam.width, cam.height, image.rgb});
  });
  return raw;
}

void write_raw_scan(const std::filesystem::path& path, const RawScan& raw, const Provenance& provenance) {
  H5File file = H5File::create(path);
  semap::write_raw_scan(file, raw);
  write_provenance(file, provenance);
  file.close();
}

void write_scan_truth(const std::filesystem::path& path, const SimulatedScan& scan, const std::vector<int>& object_of_link,
                      int index, const Provenance& provenance) {
  H5File file = H5File::create(path);
  file.write<double>("/true_pose", {scan.true_pose.x, scan.true_pose.y, scan.true_pose.yaw}, {3});
  file.set_attribute("/", "scan_index", std::int64_t(index));
  for (std::size_t k = 0; k < scan.sweeps.size(); ++k) {
    const std::string g = "/sweeps/" + std::to_string(k);
    std::vector<std::int32_t> objects;
    objects.reserve(scan.sweeps[k].link.size());
    for (auto link : scan.sweeps[k].link) objects.push_back(object_of_link[link]);
    file.write<std::int32_t>(g + "/object", objects, {objects.size()});
    file.write<double>(g + "/true_base_from_sweep", matrix_row_major(scan.true_base_from_sweep[k]), {4, 4});
  }
  for (std::size_t j = 0; j < scan.images.size(); ++j)
    file.write<double>("/images/" + std::to_string(j) + "/true_base_from_camera", matrix_row_major(scan.images[j].true_base_from_camera), {4, 4});
  write_provenance(file, provenance);
  file.close();
}

void write_path(const std::filesystem::path& path, const std::filesystem::path& truth_path, const DrivenPath& drive, const PathParams& params,
                const Provenance& provenance, const Provenance& truth_provenance) {
  const std::uint64_t n = drive.samples.size(), beams = std::uint64_t(params.beams);
  std::vector<double> odometry, truth;
  std::vector<float> ranges;
  ranges.reserve(n * beams);
  for (const auto& s : drive.samples) {
    odometry.insert(odometry.end(), {s.odometry.x, s.odometry.y, s.odometry.yaw});
    truth.insert(truth.end(), {s.truth.x, s.truth.y, s.truth.yaw});
    ranges.insert(ranges.end(), s.ranges.begin(), s.ranges.end());
  }
  H5File file = H5File::create(path);
  file.write<double>("/odometry", odometry, {n, 3});
  file.write<float>("/ranges", ranges, {n, beams});
  file.write<std::int64_t>("/scan_sample", drive.scan_sample, {drive.scan_sample.size()});
  file.set_attribute("/ranges", "angle_min_rad", -params.fov_deg / 2 * M_PI / 180);
  file.set_attribute("/ranges", "angle_increment_rad", beams > 1 ? params.fov_deg / double(beams - 1) * M_PI / 180 : 0.0);
  file.set_attribute("/ranges", "range_max_m", params.max_range);
  file.write<double>("/laser_in_base", {params.laser.x(), params.laser.y(), params.laser.z()}, {3});
  write_provenance(file, provenance);
  file.close();
  H5File t = H5File::create(truth_path);
  t.write<double>("/true_poses", truth, {n, 3});
  write_provenance(t, truth_provenance);
  t.close();
}

void write_trajectory(const std::filesystem::path& path, const Episode& episode, const Provenance& provenance) {
  H5File file = H5File::create(path);
  std::vector<double> positions;
  for (const auto& p : episode.trajectory) positions.insert(positions.end(), {p.x(), p.y(), p.z()});
  file.write<double>("/positions", positions, {episode.trajectory.size(), 3});
  file.write<double>("/grasp", {episode.trajectory.front().x(), episode.trajectory.front().y(), episode.trajectory.front().z()}, {3});
  file.set_attribute("/positions", "frame", std::string("base of the standpoint the scans before and after were taken from"));
  write_provenance(file, provenance);
  file.close();
}

void write_truth_json(const std::filesystem::path& path, const DatasetInfo& info,
                      const std::vector<SimulatedScan>& scans, const std::vector<Episode>& episodes,
                      const std::vector<FrontNotOpened>& not_opened, const std::vector<SkippedVisual>& skipped) {
  nlohmann::json objects = nlohmann::json::array(), surfaces = nlohmann::json::array();
  for (const auto& o : info.objects) {
    nlohmann::json rotation = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rotation.push_back({o.pose.linear()(r, 0), o.pose.linear()(r, 1), o.pose.linear()(r, 2)});
    nlohmann::json j = {
        {"id", o.id},
        {"type", to_string(o.type)},
        {"parent", o.parent >= 0 ? nlohmann::json(info.objects[o.parent].id) : nlohmann::json(nullptr)},
        {"box", {{"centre", vec(o.pose.translation())}, {"rotation", rotation}, {"extents", vec(o.extents)}}},
        {"joint", nullptr},
        {"why", info.scene->links[std::size_t(o.link)].type_reason}};
    if (!o.container.empty()) j["container"] = o.container;
    if (o.type == ObjectType::Knob)
      j["front"] = o.front >= 0 ? nlohmann::json(info.objects[o.front].id) : nlohmann::json(nullptr);
    if (o.joint) {
      j["joint"] = {{"name", o.joint->name}, {"type", o.joint->type}, {"axis", vec(o.joint->axis)}, {"origin", vec(o.joint->origin)},
                    {"lower", o.joint->lower}, {"upper", o.joint->upper}, {"value", o.joint->value}};
    }
    objects.push_back(j);
    if (o.type == ObjectType::CounterTop || o.type == ObjectType::Table || o.type == ObjectType::Shelf) {
      // The top face of the box, for boxes lying flat (as every support surface here does).
      nlohmann::json polygon = nlohmann::json::array();
      const double half_z = o.extents.z() / 2;
      for (const auto& [sx, sy] : std::vector<std::pair<double, double>>{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        const Eigen::Vector3d corner = o.pose * Eigen::Vector3d(sx * o.extents.x() / 2, sy * o.extents.y() / 2, half_z);
        polygon.push_back({corner.x(), corner.y()});
      }
      surfaces.push_back({{"object", o.id}, {"type", to_string(o.type)}, {"height", (o.pose * Eigen::Vector3d(0, 0, half_z)).z()},
                          {"area", o.extents.x() * o.extents.y()}, {"polygon", polygon}});
    }
  }
  nlohmann::json poses = nlohmann::json::array();
  for (std::size_t i = 0; i < scans.size(); ++i) {
    nlohmann::json turns = nlohmann::json::array();
    for (const auto& t : scans[i].true_base_from_sweep) turns.push_back(std::atan2(t.linear()(1, 0), t.linear()(0, 0)));
    poses.push_back({{"scan", i}, {"x", scans[i].true_pose.x}, {"y", scans[i].true_pose.y}, {"yaw", scans[i].true_pose.yaw},
                     {"sweep_turns", turns}, {"raw", "scans/scan_" + std::string(i < 10 ? "00" : i < 100 ? "0" : "") + std::to_string(i) + ".h5"}});
  }
  nlohmann::json interactions = nlohmann::json::array();
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    const auto& e = episodes[i];
    interactions.push_back({{"interaction", i}, {"front", info.objects[e.front].id}, {"handle", info.objects[e.handle].id},
                            {"joint", e.joint}, {"opened_to", e.opened_to}, {"slipped", e.slipped}, {"samples", e.trajectory.size()},
                            {"standpoint", {{"x", e.standpoint.x}, {"y", e.standpoint.y}, {"yaw", e.standpoint.yaw}}}});
  }
  nlohmann::json unopened = nlohmann::json::array(), left_out = nlohmann::json::array();
  for (const auto& f : not_opened)
    unopened.push_back({{"front", info.objects[std::size_t(f.front)].id}, {"why", f.why}});
  for (const auto& v : skipped) left_out.push_back({{"link", v.link}, {"mesh", v.mesh}});
  const nlohmann::json truth = {
      {"schema", "semap.truth"},
      {"schema_version", 1},
      {"scene", info.scene->name},
      {"objects", objects},
      {"scan_poses", poses},
      {"surfaces", surfaces},
      {"interactions", interactions},
      {"fronts_not_opened", unopened},
      {"skipped_visuals", left_out},
      {"labels", "truth/scan_NNN.h5: /sweeps/K/object holds each point's index into objects, -1 for none"}};
  std::ofstream out(path, std::ios::binary);
  out << truth.dump(1) << "\n";
  if (!out.flush()) throw InternalError("cannot write " + path.string());
}

void write_parts_table(const std::filesystem::path& path, const Scene& scene, const DatasetInfo& info) {
  std::string text =
      "# The scene's parts\n\nEvery link of " + scene.name +
      ", the joint that carries it, the size of its own geometry, and the truth object it belongs to with the rule "
      "that typed it (docs/simulator.md). Links without a type belong to the typed link above them, or to none.\n\n"
      "| link | joint | size (cm) | type | object | why |\n|---|---|---|---|---|---|\n";
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    const Link& link = scene.links[l];
    std::string joint = "root";
    if (link.parent_joint >= 0) {
      const Joint& j = scene.joints[std::size_t(link.parent_joint)];
      static const char* kJointNames[] = {"fixed", "prismatic", "revolute", "continuous"};
      joint = j.name + " (" + kJointNames[int(j.type)] + ")";
    }
    Eigen::AlignedBox3d box;
    for (const auto& v : link.visuals) box.extend(visual_bounds(v));
    const std::string size = box.isEmpty() ? "-"
                                           : fmt::format("{:.1f} x {:.1f} x {:.1f}", box.sizes().x() * 100,
                                                         box.sizes().y() * 100, box.sizes().z() * 100);
    const int object = info.object_of_link[l];
    text += fmt::format("| {} | {} | {} | {} | {} | {} |\n", link.name, joint, size,
                        link.type == ObjectType::None ? "" : to_string(link.type),
                        object >= 0 ? info.objects[std::size_t(object)].id : "", link.type_reason);
  }
  write_file_atomically(path, text);
}

void write_notes(const std::filesystem::path& path, const DatasetInfo& info, const std::vector<SkippedVisual>& skipped,
                 const std::vector<FrontNotOpened>& not_opened) {
  std::string text = "# What the dataset lacks\n\n";
  if (!skipped.empty()) {
    text +=
        "Mesh visuals left out because their files do not exist (simulate.skip_missing_meshes = true):\n\n| link | "
        "mesh |\n|---|---|\n";
    for (const auto& v : skipped) text += "| " + v.link + " | " + v.mesh + " |\n";
    text += "\n";
  }
  if (!not_opened.empty()) {
    text +=
        "Fronts the robot did not open (the map types them from their shape and marks them not opened):\n\n| front | "
        "why |\n|---|---|\n";
    for (const auto& f : not_opened) text += "| " + info.objects[std::size_t(f.front)].id + " | " + f.why + " |\n";
  }
  write_file_atomically(path, text);
}

void write_topdown(const std::filesystem::path& path, const RayCaster& caster, const Scene& scene, const std::vector<SimulatedScan>& scans,
                   const DrivenPath& drive) {
  const auto bounds = world_bounds(scene);
  const double resolution = 0.01;  // m per pixel
  const int width = std::max(1, int((bounds.sizes().x()) / resolution)), height = std::max(1, int(bounds.sizes().y() / resolution));
  // Orthographic view from just under the lowest ceiling's underside, looking down.
  double top = bounds.max().z() + 0.5;
  const auto poses = scene.world_from_link();
  for (std::size_t l = 0; l < scene.links.size(); ++l)
    if (scene.links[l].type == ObjectType::Ceiling)
      for (const auto& v : scene.links[l].visuals)
        top = std::min(top, transformed_box(visual_bounds(v), poses[l]).min().z() - 0.01);
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3f origin(float(bounds.min().x() + (u + 0.5) * resolution), float(bounds.max().y() - (v + 0.5) * resolution), float(top));
      Hit hit;
      if (!caster.cast(origin, Eigen::Vector3f(0, 0, -1), 0.f, 100.f, hit)) continue;
      // Darker with depth below the view, so heights read at a glance.
      const double shade = std::clamp(1.0 - 0.25 * hit.distance / std::max(0.1, top - bounds.min().z()), 0.5, 1.0);
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(std::uint8_t((hit.rgb & 255) * shade), std::uint8_t(((hit.rgb >> 8) & 255) * shade),
                                            std::uint8_t(((hit.rgb >> 16) & 255) * shade));
    }
  auto pixel = [&](double x, double y) {
    return cv::Point(int((x - bounds.min().x()) / resolution), int((bounds.max().y() - y) / resolution));
  };
  // The driven path (truth) in orange, odometry's belief of it dashed in grey.
  for (std::size_t k = 1; k < drive.samples.size(); ++k) {
    const auto& a = drive.samples[k - 1], &b = drive.samples[k];
    cv::line(image, pixel(a.truth.x, a.truth.y), pixel(b.truth.x, b.truth.y), cv::Scalar(0, 140, 255), 2, cv::LINE_AA);
    if (k % 2) cv::line(image, pixel(a.odometry.x, a.odometry.y), pixel(b.odometry.x, b.odometry.y), cv::Scalar(120, 120, 120), 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const auto& p = scans[i].true_pose;
    const cv::Point c = pixel(p.x, p.y);
    cv::circle(image, c, 18, cv::Scalar(180, 60, 0), 3, cv::LINE_AA);
    cv::line(image, c, pixel(p.x + 0.3 * std::cos(p.yaw), p.y + 0.3 * std::sin(p.yaw)), cv::Scalar(180, 60, 0), 3, cv::LINE_AA);
    cv::putText(image, std::to_string(i), c + cv::Point(20, -20), cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  }
  // Scale bar: one metre.
  const cv::Point bar(30, height - 30);
  cv::line(image, bar, bar + cv::Point(int(1.0 / resolution), 0), cv::Scalar(0, 0, 0), 4);
  cv::putText(image, "1 m", bar + cv::Point(int(0.35 / resolution), -12), cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  cv::Mat rgb;
  cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  const auto png = encode_png(Image{rgb.cols, rgb.rows, std::vector<std::uint8_t>(rgb.data, rgb.data + rgb.total() * 3)});
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  if (!out.flush()) throw InternalError("cannot write " + path.string());
}

}  // namespace semap::simulate
