#pragma once
// Writing a simulated dataset folder (the stage's I/O, kept out of the algorithms):
//   scans/scan_NNN.h5         raw scans: what the pipeline reads (raw_scan)
//   truth.json                objects, true scan poses, horizontal surfaces
//   truth/scan_NNN.h5         per-point object labels and true poses (scan_truth), kept apart
//   topdown.png               the scene from above with the scan poses
#include <filesystem>
#include <vector>

#include "path.hpp"
#include "poses.hpp"
#include "raycaster.hpp"
#include "semap/common/provenance.hpp"
#include "semap/common/raw_scan.hpp"
#include "simulate.hpp"
#include "truth.hpp"
#include "urdf_scene.hpp"

namespace semap::simulate {

struct DatasetInfo {
  const Scene* scene = nullptr;
  std::vector<TruthObject> objects;
  std::vector<int> object_of_link;
  ScanParams params;
};

// What the robot recorded at a scan pose, as the pipeline reads it (images PNG-encoded).
RawScan raw_scan_of(const SimulatedScan& scan, const ScanParams& params, int index);
void write_raw_scan(const std::filesystem::path& path, const RawScan& raw, const Provenance& provenance);
void write_scan_truth(const std::filesystem::path& path, const SimulatedScan& scan, const std::vector<int>& object_of_link,
                      int index, const Provenance& provenance);
struct Episode {
  int front = -1, handle = -1;     // indices into the truth objects
  std::string joint;
  Pose2 standpoint;                // true
  SimulatedScan before, after;     // one sweep each, from the standpoint
  std::vector<Eigen::Vector3d> trajectory;  // gripper positions in the standpoint's base frame
  double opened_to = 0;
  bool slipped = false;
};

// A front the robot did not open, and why (no handle, no place to stand, the episode limit).
struct FrontNotOpened {
  int front = -1;  // index into the truth objects
  std::string why;
};

// path.h5 (laser_path: base-laser scans and odometry along the drive) and its truth.
void write_path(const std::filesystem::path& path, const std::filesystem::path& truth, const DrivenPath& drive, const PathParams& params,
                const Provenance& provenance, const Provenance& truth_provenance);
void write_trajectory(const std::filesystem::path& path, const Episode& episode, const Provenance& provenance);
void write_truth_json(const std::filesystem::path& path, const DatasetInfo& info,
                      const std::vector<SimulatedScan>& scans, const std::vector<Episode>& episodes,
                      const std::vector<FrontNotOpened>& not_opened, const std::vector<SkippedVisual>& skipped);
// parts.md: every link of the scene, its joint, size, type and the rule that typed it.
void write_parts_table(const std::filesystem::path& path, const Scene& scene, const DatasetInfo& info);
// notes.md: what the dataset lacks that the scene has (skipped mesh visuals, fronts not opened).
void write_notes(const std::filesystem::path& path, const DatasetInfo& info, const std::vector<SkippedVisual>& skipped,
                 const std::vector<FrontNotOpened>& not_opened);
void write_topdown(const std::filesystem::path& path, const RayCaster& caster, const Scene& scene,
                   const std::vector<SimulatedScan>& scans, const DrivenPath& drive);

}  // namespace semap::simulate
