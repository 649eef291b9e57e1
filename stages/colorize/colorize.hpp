#pragma once
// Blodow et al. IV: colour for laser points. Every point of a scan pose (all sweeps merged into
// the scan frame) is projected into every image of that pose; a point takes the colour of the
// pixel it falls on where no nearer laser point hides it from the camera (a depth buffer of
// the scan's own points), averaged over the images that see it. Points no image sees are
// flagged, not painted black. Pure algorithm: no I/O.
#include <cstddef>
#include <vector>

#include "semap/common/image.hpp"
#include "semap/common/pointcloud.hpp"
#include "semap/common/raw_scan.hpp"

namespace semap::colorize {

struct Params {
  double occlusion_tolerance = 0.05;  // m: a point up to this far behind the nearest one still counts as seen
  int splat_radius = 2;               // px: each point covers this neighbourhood in the depth buffer
  double min_depth = 0.1;             // m in front of the camera
  bool geometry_without_images = false;  // a scan with no images: its merged sweeps, no colour (else an error)
};

struct Report {
  std::size_t points = 0, seen = 0, occluded = 0;  // occluded: in some image's view but hidden there
  double images_per_seen_point = 0;
};

// `images[j]` is the decoded `scan.images[j]`.
PointCloud colorize(const RawScan& scan, const std::vector<Image>& images, const Params& params, Report& report);

}  // namespace semap::colorize
