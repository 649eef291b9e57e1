#pragma once
// Writing a simulated dataset folder (the stage's I/O, kept out of the algorithms):
//   scans/scan_NNN.h5         raw scans: what the pipeline reads (raw_scan)
//   truth.json                objects, true scan poses, horizontal surfaces
//   truth/scan_NNN.h5         per-point object labels and true poses (scan_truth), kept apart
//   topdown.png               the scene from above with the scan poses
#include <filesystem>
#include <vector>

#include "raycaster.hpp"
#include "semap/common/provenance.hpp"
#include "simulate.hpp"
#include "truth.hpp"

namespace semap::simulate {

struct DatasetInfo {
  const Scene* scene = nullptr;
  std::vector<TruthObject> objects;
  std::vector<int> object_of_link;
  ScanParams params;
};

void write_raw_scan(const std::filesystem::path& path, const SimulatedScan& scan, const ScanParams& params, int index,
                    const Provenance& provenance);
void write_scan_truth(const std::filesystem::path& path, const SimulatedScan& scan, const std::vector<int>& object_of_link,
                      int index, const Provenance& provenance);
void write_truth_json(const std::filesystem::path& path, const DatasetInfo& info, const std::vector<SimulatedScan>& scans);
void write_topdown(const std::filesystem::path& path, const RayCaster& caster, const Scene& scene,
                   const std::vector<SimulatedScan>& scans);

}  // namespace semap::simulate
