// semap-colorize: colour laser points from the scan's images (Blodow et al. IV).
#include <tbb/parallel_for.h>


#include "colorize.hpp"
#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/log.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/progress.hpp"
#include "semap/common/stage.hpp"
#include "semap/common/threads.hpp"

namespace {

namespace fs = std::filesystem;

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "colorize",
      "project laser points into the scan's images for colour; merge the sweeps of a pose into one cloud",
      {{"scan", "raw_scan", "one raw scan (HDF5); or give dataset", false},
       {"dataset", "dataset", "a dataset folder: every scans/scan_*.h5 in it", false}},
      {{"cloud", "colourised_scan", "with --in scan: XYZRGB + flags PCD in the scan frame", false},
       {"clouds", "colourised_scans", "with --in dataset: folder of scan_NNN.pcd, one per raw scan", false, false, OutputKind::Folder}},
      {real_param("occlusion_tolerance", 0.05, "m", "a point this far behind the nearest laser point on its pixel still counts as seen", 0.0, 10.0),
       integer_param("splat_radius", 2, "px", "neighbourhood each laser point covers in the depth buffer", 0, 50),
       real_param("min_depth", 0.1, "m", "nearest distance in front of the camera that is coloured", 0.0, 10.0),
       choice_param("without_images", "refuse", {"refuse", "geometry"},
                    "a scan with no images (real scans without a camera): refuse it, or pass its merged sweeps on without colour")}};
  return s;
}

semap::PointCloud colorize_file(const fs::path& path, const semap::colorize::Params& params) {
  const semap::RawScan scan = semap::read_raw_scan(path);
  std::vector<semap::Image> images(scan.images.size());
  tbb::parallel_for(std::size_t(0), scan.images.size(), [&](std::size_t j) {
    images[j] = semap::decode_png(scan.images[j].png, path.string() + ": /images/" + std::to_string(j) + "/png");
  });
  semap::colorize::Report report;
  semap::PointCloud cloud;
  try {
    cloud = semap::colorize::colorize(scan, images, params, report);
  } catch (const semap::InputError& e) {
    throw semap::InputError(path.string(), e.problem());
  }
  semap::log().info("{}: {} points, {} coloured ({:.1f}%, {:.2f} images each), {} hidden from every camera, {} out of view",
                    path.filename().string(), report.points, report.seen, 100.0 * double(report.seen) / double(std::max<std::size_t>(1, report.points)),
                    report.images_per_seen_point, report.occluded, report.points - report.seen - report.occluded);
  return cloud;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    semap::colorize::Params params;
    params.occlusion_tolerance = ctx.config().real("occlusion_tolerance");
    params.splat_radius = int(ctx.config().integer("splat_radius"));
    params.min_depth = ctx.config().real("min_depth");
    params.geometry_without_images = ctx.config().string("without_images") == "geometry";
    if (ctx.single_not_folder("scan", "dataset", "cloud", "clouds")) {
      ctx.write_cloud("cloud", colorize_file(ctx.input("scan"), params), "colourised_scan", 1);
      return;
    }
    const auto scans = ctx.folder_files("dataset", "scans", ".h5");
    ctx.write_directory("clouds", "colourised_scans", 1, [&](const fs::path& dir) {
      semap::Progress progress("colorize", scans.size());
      // Scans side by side keep both cores busy through each one's reading and encoding.
      semap::parallel_for_each_index(scans.size(), [&](std::size_t i) {
        semap::write_file_atomically(dir / (scans[i].stem().string() + ".pcd"),
                                     semap::encode_pcd(colorize_file(scans[i], params), semap::PcdFormat::BinaryCompressed));
        progress.advance();
      });
    });
  });
}
