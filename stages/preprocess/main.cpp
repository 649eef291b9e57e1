// semap-preprocess: filtered scan with normals and curvature (Blodow et al. IV-A).
#include "preprocess.hpp"
#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/log.hpp"
#include "semap/common/progress.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/stage.hpp"
#include "semap/common/threads.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "preprocess",
      "statistical outlier removal, optional voxel grid, normals and curvature by local PCA",
      {{"cloud", "scan_cloud", "point cloud (PCD, any PCL field layout with x y z); or give clouds", false},
       {"clouds", "colourised_scans", "a folder of PCD clouds (semap-colorize's clouds), each preprocessed", false}},
      {{"cloud", "preprocessed_scan", "with --in cloud: PointXYZRGBNormal PCD with curvature", false},
       {"clouds", "preprocessed_scans", "with --in clouds: folder of preprocessed PCDs, named as their inputs", false,
        false, OutputKind::Folder}},
      {off_or_at_least(
           real_param("voxel_size", 0.0, "m", "voxel grid leaf size applied first; 0 keeps every point", 0.0, 10.0),
           0.001, "a laser's range noise is millimetres: a finer grid keeps every point, only slower"),
       real_param(
           "veiling_min_angle_deg", 0.0, "deg",
           "drop a point lying behind a neighbouring return of its line on a segment within this angle of its beam "
           "(mixed points at depth edges, grazing returns; the scans in beam order); 0 = off",
           0.0, 45.0),
       bool_param("remove_outliers", true, "statistical outlier removal on or off"),
       integer_param("outlier_mean_k", 20, "points", "neighbours whose mean distance is compared", 1, 1000),
       real_param("outlier_stddev_mul", 1.0, "sigma", "keep points whose mean distance <= mean + this x stddev", 0.0,
                  100.0),
       choice_param("normal_search", "knn", {"knn", "radius"}, "neighbourhood for the local PCA"),
       integer_param("normal_k", 20, "points", "neighbours for the PCA in knn mode (query point included)", 3, 1000),
       real_param("normal_radius", 0.05, "m", "neighbourhood radius in radius mode", 0.001, 10.0),
       bool_param("drop_without_normal", true, "drop points with fewer than 3 neighbours (radius mode)")}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace pp = semap::preprocess;
    const auto& c = ctx.config();
    pp::Params params;
    params.voxel_size = c.real("voxel_size");
    params.veiling_min_angle_deg = c.real("veiling_min_angle_deg");
    params.remove_outliers = c.boolean("remove_outliers");
    params.outlier_mean_k = int(c.integer("outlier_mean_k"));
    params.outlier_stddev_mul = c.real("outlier_stddev_mul");
    params.normal_search = pp::parse_normal_search(c.string("normal_search"));
    params.normal_k = int(c.integer("normal_k"));
    params.normal_radius = c.real("normal_radius");
    params.drop_without_normal = c.boolean("drop_without_normal");

    auto process = [&](const std::filesystem::path& path) {
      pp::Report report;
      const semap::PointCloud input = semap::read_pcd(path);
      // Nothing to preprocess is a bad input, not an empty result that fails later stages.
      if (input.empty()) throw semap::InputError(path.string(), "has no points");
      semap::PointCloud output = pp::run(input, params, report);
      if (report.non_finite == report.input_points) throw semap::InputError(path.string(), "has no finite point (every coordinate NaN or infinite)");
      // A normal is the plane through a point's neighbours: fewer than 3 points span none.
      const std::size_t finite = report.input_points - report.non_finite;
      if (finite < 3)
        throw semap::InputError(path.string(), "has " + std::to_string(finite) + " finite point" + (finite == 1 ? "" : "s") +
                                                   ", too few to preprocess (a normal needs 3 points)");
      if (output.empty())
        throw semap::InputError(path.string(), "none of its " + std::to_string(finite) + " finite points is left (" + std::to_string(report.outliers) +
                                                   " outliers, " + std::to_string(report.without_normal) + " without a normal): too few points to preprocess");
      semap::log().info(
          "{}: {} points in, {} non-finite, {} veiling, {} after voxel grid, {} outliers (mean distance > "
          "{:.4f} m), {} without normal, {} out",
          path.filename().string(), report.input_points, report.non_finite, report.veiling, report.after_voxel,
          report.outliers, report.outlier_threshold, report.without_normal, report.output_points);
      return output;
    };
    if (ctx.single_not_folder("cloud", "clouds", "cloud", "clouds")) {
      ctx.write_cloud("cloud", process(ctx.input("cloud")), "preprocessed_scan", 1);
      return;
    }
    const auto clouds = ctx.folder_files("clouds", "", ".pcd");
    ctx.write_directory("clouds", "preprocessed_scans", 1, [&](const std::filesystem::path& dir) {
      semap::Progress progress("preprocess", clouds.size());
      // Two scans at a time keep both cores busy through each one's reading and encoding.
      semap::parallel_for_each_index(clouds.size(), [&](std::size_t i) {
        semap::write_file_atomically(dir / clouds[i].filename(), semap::encode_pcd(process(clouds[i]), semap::PcdFormat::BinaryCompressed));
        progress.advance();
      });
    });
  });
}
