#include "semap/common/artifacts.hpp"

#include <map>

#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/provenance.hpp"

namespace semap {

const std::vector<ArtifactSchema>& artifact_schemas() {
  static const std::vector<ArtifactSchema> schemas = {
      {"cloud_truth", 1, "truth of a generated cloud: per-point surface label (0 = outlier) and true normal",
       {{"/labels", "uint32", {-2}}, {"/normals", "float32", {-2, 3}}}},
      // Sweeps and images are numbered groups; the schema names the first of each.
      {"raw_scan", 1, "one scan pose: laser sweeps in their base frames, images, odometry estimate",
       {{"/odometry", "float64", {3}}, {"/sweeps/0/points", "float32", {-1, 3}}, {"/sweeps/0/sensor_origin", "float32", {3}},
        {"/sweeps/0/base_from_sweep", "float64", {4, 4}}}},
      {"scan_truth", 1, "truth of one raw scan: true pose, per-point object index, true sweep and camera poses",
       {{"/true_pose", "float64", {3}}, {"/sweeps/0/object", "int32", {-1}}, {"/sweeps/0/true_base_from_sweep", "float64", {4, 4}}}},
      {"gripper_trajectory", 1, "gripper positions recorded while a front was pulled open, in the robot's base frame",
       {{"/positions", "float64", {-1, 3}}, {"/grasp", "float64", {3}}}},
      {"laser_path", 1, "base-laser scans and odometry along the drive between scan poses",
       {{"/odometry", "float64", {-2, 3}}, {"/ranges", "float32", {-2, -1}}, {"/scan_sample", "int64", {-1}}, {"/laser_in_base", "float64", {3}}}},
      {"poses", 2, "map-from-scan transforms of the scans and the per-scan, per-pair and pose-graph results of registration",
       {{"/map_from_scan", "float64", {-2, 4, 4}}, {"/odometry", "float64", {-2, 4, 4}}, {"/registered", "int32", {-2}},
        {"/to_map/converged", "int32", {-2}}, {"/to_map/fitness", "float64", {-2}}, {"/pairs/target", "int32", {-3}},
        {"/pairs/source", "int32", {-3}}, {"/pairs/converged", "int32", {-3}}, {"/pairs/target_from_source", "float64", {-3, 4, 4}}}},
      {"slam_poses", 1, "semap-slam's optimised trajectory, each scan's map-from-scan, line landmarks and their observations",
       {{"/trajectory", "float64", {-1, 3}}, {"/scan_sample", "int64", {-2}}, {"/map_from_scan", "float64", {-2, 4, 4}},
        {"/odometry", "float64", {-2, 4, 4}}, {"/registered", "int32", {-2}}, {"/landmarks/line", "float64", {-3, 2}},
        {"/landmarks/segment", "float64", {-3, 2, 2}}, {"/landmarks/observations", "int32", {-3}}, {"/observations/sample", "int32", {-4}},
        {"/observations/landmark", "int32", {-4}}}},
      {"path_truth", 1, "true poses of the laser_path samples", {{"/true_poses", "float64", {-1, 3}}}},
      {"planes", 1, "main axes and the planes along them: coefficients, label, inlier indices, hull polygon",
       {{"/axes", "float64", {3, 3}}, {"/coefficients", "float64", {-2, 4}}, {"/axis", "int32", {-2}}, {"/label", "int32", {-2}},
        {"/area", "float64", {-2}}, {"/centroid", "float64", {-2, 3}}, {"/inliers", "uint32", {-1}}, {"/inlier_offsets", "int64", {-1}},
        {"/hull", "float64", {-1, 3}}, {"/hull_offsets", "int64", {-1}}}},
      {"fixtures", 1, "handles (line segments) and knobs (circles) in front of the fronts, with their front plane",
       {{"/handles/front", "int32", {-2}}, {"/handles/segment", "float64", {-2, 2, 3}}, {"/handles/radius", "float64", {-2}},
        {"/handles/points", "int32", {-2}}, {"/knobs/front", "int32", {-3}}, {"/knobs/centre", "float64", {-3, 3}},
        {"/knobs/radius", "float64", {-3}}, {"/knobs/points", "int32", {-3}}}},
      {"articulation", 1, "articulation models per interaction: joint type, axis, origin, radius, range, residual, BIC of each model",
       {{"/type", "int32", {-2}}, {"/samples", "int32", {-2}}, {"/axis", "float64", {-2, 3}}, {"/origin", "float64", {-2, 3}},
        {"/radius", "float64", {-2}}, {"/range", "float64", {-2}}, {"/rms", "float64", {-2}}, {"/bic", "float64", {-2, 3}}}},
      {"hypotheses", 1, "door and drawer front hypotheses: fixtures, rectangle in the front plane, colour model, points, ambiguity",
       {{"/plane", "int32", {-2}}, {"/rectangle", "float64", {-2, 4, 3}}, {"/width", "float64", {-2}}, {"/height", "float64", {-2}},
        {"/colour_median", "float64", {-2}}, {"/colour_mad", "float64", {-2}}, {"/ambiguous", "int32", {-2}},
        {"/fixture_offsets", "int64", {-1}}, {"/fixtures", "int32", {-1}}, {"/point_offsets", "int64", {-1}}, {"/points", "uint32", {-1}}}},
      {"octree_labels", 1, "fringe voxels of an occupancy octree: free voxels beside unknown space, in a height band",
       {{"/fringe", "float64", {-1, 3}}}},
      {"costmaps", 1, "next-best-view costmaps: fringe, occupied and combined cost per heading bin, the navigation map",
       {{"/fringe_cost", "float32", {-2, -3, -4}}, {"/occupied_cost", "float32", {-2, -3, -4}}, {"/cost", "float32", {-2, -3, -4}},
        {"/navigable", "uint8", {-3, -4}}}},
      {"views", 1, "candidate views ranked by score: pose (x, y, yaw), reward, entropy, fringe and occupied voxels seen",
       {{"/pose", "float64", {-2, 3}}, {"/reward", "float64", {-2}}, {"/entropy", "float64", {-2}}, {"/score", "float64", {-2}},
        {"/fringe_seen", "int32", {-2}}, {"/occupied_seen", "int32", {-2}}}},
      {"map", 1, "the semantic object map: objects with type, box pose and extents, parent, joint; what is missing",
       {{"/type", "int32", {-2}}, {"/parent", "int32", {-2}}, {"/pose", "float64", {-2, 4, 4}}, {"/extents", "float64", {-2, 3}},
        {"/joint/type", "int32", {-2}}, {"/joint/axis", "float64", {-2, 3}}, {"/joint/origin", "float64", {-2, 3}},
        {"/joint/lower", "float64", {-2}}, {"/joint/upper", "float64", {-2}}}},
      {"surfaces", 1, "horizontal surfaces: height, normal, convex hull in the level frame, areas, the scans each was seen in",
       {{"/height", "float64", {-2}}, {"/normal", "float64", {-2, 3}}, {"/area", "float64", {-2}}, {"/hull_area", "float64", {-2}},
        {"/points", "int64", {-2}}, {"/hull", "float64", {-1, 2}}, {"/hull_offsets", "int64", {-3}}, {"/scans", "int32", {-1}},
        {"/scan_offsets", "int64", {-3}}, {"/indices", "uint32", {-1}}, {"/index_offsets", "int64", {-3}}, {"/frame", "float64", {3, 3}}}},
  };
  return schemas;
}

const ArtifactSchema* find_artifact_schema(const std::string& type) {
  for (const auto& s : artifact_schemas())
    if (s.type == type) return &s;
  return nullptr;
}

void check_schema(const H5File& file, const std::string& artifact_type) {
  const ArtifactSchema* schema = find_artifact_schema(artifact_type);
  if (!schema) throw InternalError("no schema for artifact type " + artifact_type);
  check_artifact_type(file.path(), file, artifact_type, schema->version);
  std::map<std::int64_t, std::uint64_t> named_lengths;
  for (const auto& d : schema->datasets) {
    const DatasetInfo info = file.info(d.path);
    if (info.type != d.type) throw InputError(file.path().string(), "dataset " + d.path + " is " + info.type + ", expected " + d.type);
    if (info.dims.size() != d.shape.size())
      throw InputError(file.path().string(), "dataset " + d.path + " has rank " + std::to_string(info.dims.size()) +
                                                 ", expected " + std::to_string(d.shape.size()));
    for (std::size_t k = 0; k < d.shape.size(); ++k) {
      const std::int64_t want = d.shape[k];
      if (want >= 0 && info.dims[k] != std::uint64_t(want))
        throw InputError(file.path().string(), "dataset " + d.path + " dimension " + std::to_string(k) + " is " +
                                                   std::to_string(info.dims[k]) + ", expected " + std::to_string(want));
      if (want < -1) {
        const auto [it, inserted] = named_lengths.emplace(want, info.dims[k]);
        if (!inserted && it->second != info.dims[k])
          throw InputError(file.path().string(), "dataset " + d.path + " has " + std::to_string(info.dims[k]) +
                                                     " entries where the other datasets have " + std::to_string(it->second));
      }
    }
  }
}

}  // namespace semap
