// semap-generate-cloud: a small synthetic scan and its truth (quick start and tests).
#include <string>

#include "generate_cloud.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/stage.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "generate-cloud",
      "synthetic room corner with a table and a ball, range noise and outliers, with truth",
      {},
      {{"cloud", "scan_cloud", "XYZRGB PCD with the sensor origin as VIEWPOINT"},
       {"truth", "cloud_truth", "HDF5: per-point surface label and true normal", false}},
      {integer_param("points", 60000, "points", "surface points before outliers", 10, 50'000'000),
       real_param("noise_sigma", 0.003, "m", "range noise along the line of sight (standard deviation)", 0.0, 1.0),
       real_param("outlier_fraction", 0.02, "", "outliers added, as a fraction of the surface points", 0.0, 1.0)}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace gc = semap::generate_cloud;
    gc::Params params;
    params.points = ctx.config().integer("points");
    params.noise_sigma = ctx.config().real("noise_sigma");
    params.outlier_fraction = ctx.config().real("outlier_fraction");
    params.seed = ctx.seed();
    gc::Truth truth;
    const semap::PointCloud cloud = gc::generate(params, truth);
    semap::log().info("generated {} points ({} surfaces)", cloud.size(), truth.surface_names.size());
    ctx.write_cloud("cloud", cloud, "scan_cloud", 1);
    if (!ctx.has_output("truth")) return;
    ctx.write_hdf5("truth", "cloud_truth", 1, [&](semap::H5File& file) {
      const std::uint64_t n = truth.labels.size();
      file.write("/labels", truth.labels, {n});
      std::vector<float> normals;
      for (const auto& v : truth.normals) normals.insert(normals.end(), {v.x(), v.y(), v.z()});
      file.write("/normals", normals, {n, 3});
      std::string names;
      for (const auto& s : truth.surface_names) names += (names.empty() ? "" : ",") + s;
      file.set_attribute("/labels", "surface_names", names);
    });
  });
}
