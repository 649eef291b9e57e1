// semap-fronts: door and drawer hypotheses by colour region growing from the fixtures
// (Blodow et al. V-B); without planes and fixtures, the cloud's colour regions.
#include <tbb/parallel_for.h>

#include <algorithm>

#include "fronts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/geometry.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/pcd_io.hpp"
#include "semap/common/raw_scan.hpp"
#include "semap/common/stage.hpp"

namespace {

namespace fs = std::filesystem;

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "fronts",
      "door and drawer hypotheses: colour regions (median, MAD) grown from each fixture over its front plane, "
      "rectangles, ambiguity",
      {{"cloud", "registered_cloud", "the cloud the planes and fixtures were found in"},
       {"planes", "planes", "semap-planes' planes of that cloud", false},
       {"fixtures", "fixtures", "semap-fixtures' handles and knobs", false},
       {"dataset", "dataset",
        "with poses: the scans' colour images, for each front plane's texture (gap lines between fronts)", false},
       {"poses", "poses", "with dataset: semap-register's poses of the map the planes were found in", false}},
      {{"hypotheses", "hypotheses", "HDF5: per hypothesis its fixtures, rectangle, colour model, points, ambiguity",
        false},
       {"picture", "fronts_picture", "PNG: the front planes with the rectangles and fixtures over the colour points",
        false},
       {"regions", "colour_regions",
        "without planes and fixtures: the cloud with a label per point (its colour region, 0 none)", false}},
      {real_param("seed_radius", 0.05, "m", "seeds: front points this far around a fixture's footprint", 0.001, 1.0),
       real_param("grow_radius", 0.05, "m", "region growing joins neighbours this close", 0.001, 1.0),
       real_param("alpha", 2.0, "MAD", "a neighbour joins within this many MADs of the region's median intensity", 0.0,
                  100.0),
       real_param("min_mad", 3.0, "grey levels", "the MAD is at least this (uniform colours have none)", 0.0, 255.0),
       integer_param("max_iterations", 10, "iterations", "colour model re-estimations", 1, 1000),
       real_param("overlap_share", 0.1, "share", "regions sharing this share of the smaller one are ambiguous", 0.0,
                  1.0),
       real_param("same_region_iou", 0.9, "IoU", "regions this alike are one hypothesis with several fixtures", 0.0,
                  1.0),
       integer_param("min_region", 100, "points", "colour regions mode: smaller regions get label 0", 1, 100000000),
       real_param("texture_cell", 0.005, "m", "resolution of the front planes' texture from the images", 0.001, 0.1),
       real_param("texture_max_range", 2.0, "m", "images farther from a front than this add nothing to its texture",
                  0.1, 100.0),
       real_param("texture_min_step", 3.0, "grey levels", "the least change in the texture that ends a front", 0.0,
                  255.0),
       real_param("texture_occlusion_tolerance", 0.02, "m",
                  "a map point this much nearer the camera hides a texture cell", 0.0, 1.0)}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace fr = semap::fronts;
    const auto& c = ctx.config();
    fr::Params params;
    params.seed_radius = c.real("seed_radius");
    params.grow_radius = c.real("grow_radius");
    params.alpha = c.real("alpha");
    params.min_mad = c.real("min_mad");
    params.max_iterations = int(c.integer("max_iterations"));
    params.overlap_share = c.real("overlap_share");
    params.same_region_iou = c.real("same_region_iou");
    auto& log = semap::log();
    const auto& cloud_path = ctx.input("cloud");
    semap::PointCloud cloud = semap::read_pcd(cloud_path);
    if (!cloud.has_rgb()) log.warn("{}: no colour; regions are grown by geometry alone (connected front points)", cloud_path.filename().string());
    if (!ctx.has_input("planes") && !ctx.has_input("fixtures")) {
      if (!ctx.has_output("regions")) throw semap::InputError(cloud_path.string(), "without planes and fixtures only --out regions= can be made");
      std::size_t regions = 0;
      cloud.labels = fr::colour_regions(cloud, params, std::size_t(c.integer("min_region")), regions);
      std::size_t labelled = 0;
      for (auto l : cloud.labels) labelled += l != 0;
      // Sizes and spreads, for judging the segmentation without opening it.
      std::vector<std::vector<double>> grey(regions);
      const auto intensity = fr::intensities(cloud);
      for (std::size_t i = 0; i < cloud.size(); ++i)
        if (cloud.labels[i]) grey[cloud.labels[i] - 1].push_back(intensity[i]);
      std::vector<double> sizes, mads;
      for (const auto& g : grey) sizes.push_back(double(g.size())), mads.push_back(semap::median_and_mad(g).mad);
      std::sort(sizes.begin(), sizes.end());
      std::sort(mads.begin(), mads.end());
      auto at = [](const std::vector<double>& v, double q) { return v.empty() ? 0.0 : v[std::size_t(q * double(v.size() - 1))]; };
      log.info("{}: {} colour regions of at least {} points cover {} of {} points; sizes median {:.0f}, largest {:.0f}; grey-level MAD "
               "median {:.1f}, 90th percentile {:.1f}, largest {:.1f}",
               cloud_path.filename().string(), regions, c.integer("min_region"), labelled, cloud.size(), at(sizes, 0.5), at(sizes, 1.0),
               at(mads, 0.5), at(mads, 0.9), at(mads, 1.0));
      ctx.write_cloud("regions", cloud, "colour_regions", 1);
      return;
    }
    if (!ctx.has_input("planes") || !ctx.has_input("fixtures")) throw semap::InputError(cloud_path.string(), "give both planes and fixtures, or neither");
    if (!ctx.has_output("hypotheses")) throw semap::InputError(cloud_path.string(), "with planes and fixtures, --out hypotheses= is needed");
    const auto planes = semap::planes::read_plane_set(ctx.input("planes"));
    const auto fixtures = semap::fixtures::read_fixture_set(ctx.input("fixtures"));
    if (planes.cloud_points != cloud.size() || fixtures.cloud_points != cloud.size())
      throw semap::InputError(cloud_path.string(), "the planes and fixtures were found in another cloud (" + std::to_string(planes.cloud_points) +
                                                       " points, this one has " + std::to_string(cloud.size()) + ")");
    for (const auto& h : fixtures.handles)
      if (h.front < 0 || h.front >= int(planes.planes.size()))
        throw semap::InputError(ctx.input("fixtures").string(), "a handle's front plane is not in the planes file");
    for (const auto& k : fixtures.knobs)
      if (k.front < 0 || k.front >= int(planes.planes.size()))
        throw semap::InputError(ctx.input("fixtures").string(), "a knob's front plane is not in the planes file");
    if (ctx.has_input("dataset") != ctx.has_input("poses"))
      throw semap::InputError(cloud_path.string(), "the texture needs both --in dataset= and --in poses=");
    fr::FrontTextures textures;
    if (ctx.has_input("dataset")) {
      semap::texture::TextureParams texture;
      texture.cell = c.real("texture_cell");
      texture.max_range = c.real("texture_max_range");
      texture.occlusion_tolerance = c.real("texture_occlusion_tolerance");
      textures.walk.min_step = c.real("texture_min_step");
      // The planes a fixture is on: the walks start from their fixtures.
      std::vector<char> with_fixture(planes.planes.size(), 0);
      for (const auto& h : fixtures.handles) with_fixture[std::size_t(h.front)] = 1;
      for (const auto& k : fixtures.knobs) with_fixture[std::size_t(k.front)] = 1;
      textures.planes =
          semap::texture::plane_textures(cloud, planes, with_fixture, ctx.input("dataset"), ctx.input("poses"), texture,
                                         fr::fixture_bodies(fixtures, planes));
    }
    fr::Report report;
    const auto hypotheses =
        fr::find_fronts(cloud, planes, fixtures, params, report, ctx.has_input("dataset") ? &textures : nullptr);
    std::size_t ambiguous = 0;
    for (const auto& h : hypotheses) {
      ambiguous += h.ambiguous;
      log.info(
          "front on plane {}: {} fixtures, {:.2f} x {:.2f} m, {} points, intensity {:.0f} +- {:.1f}{}, {} sides from "
          "the texture",
          h.plane, h.fixtures.size(), h.width(), h.height(), h.points.size(), h.median, h.mad,
          h.ambiguous ? ", ambiguous: " + h.why : "", h.sides_from_texture());
    }
    log.info(
        "{} hypotheses from {} handles and {} knobs, {} ambiguous, {} merged, {} fixtures without front points around "
        "them, {} "
        "rectangles with four sides from the texture",
        hypotheses.size(), fixtures.handles.size(), fixtures.knobs.size(), ambiguous, report.merged,
        report.seeds_missing, report.from_texture);
    ctx.write_hdf5("hypotheses", "hypotheses", 1,
                   [&](semap::H5File& file) { fr::write_hypotheses(file, hypotheses, cloud.size(), report.used_colour); });
    if (ctx.has_output("picture"))
      ctx.write_bytes("picture", [&] {
        const auto png = semap::encode_png(fr::fronts_picture(cloud, planes, fixtures, hypotheses));
        return std::string(png.begin(), png.end());
      }(), "fronts_picture", 1);
  });
}
