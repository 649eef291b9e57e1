// semap-map: one semantic object map from planes, fixtures, front hypotheses and articulation
// (Blodow et al. VI). Whatever is missing is listed in the map, never invented.
#include "assemble.hpp"

#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/stage.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "map",
      "the semantic object map: furniture objects with type, box, joint and parts, from planes, fixtures, fronts and articulation",
      {{"planes", "planes", "semap-planes' planes of the registered map: walls, floor, ceiling, horizontal surfaces", false},
       {"fixtures", "fixtures", "semap-fixtures' handles and knobs", false},
       {"fronts", "hypotheses", "front hypotheses: semap-interact's (resolved by opening) or semap-fronts'", false},
       {"articulation", "articulation", "semap-interact's joints with their place in the map", false},
       {"surfaces", "surfaces", "semap-surfaces' horizontal surfaces of the same registered scans (map frame)", false}},
      {{"map", "map", "HDF5: objects with type, pose, extents, parent, joint; what is missing"}},
      {real_param("snap_distance", 0.02, "m", "front edges this close to a neighbour's become one", 0.0, 0.5),
       real_param("front_thickness", 0.02, "m", "a front's box depth (the scans see its face only)", 0.001, 0.2),
       real_param("surface_thickness", 0.03, "m", "a plane's box thickness, behind its face", 0.001, 0.5),
       real_param("fridge_min_height", 0.9, "m", "a side-hinged door at least this tall is a refrigerator's (cupboard doors under a 0.9 m counter are about 0.8 m)", 0.1, 5.0),
       real_param("knob_reach", 0.3, "m", "control knobs on or this far above a bottom-hinged door make it an oven", 0.0, 2.0),
       real_param("kitchenette_reach", 1.0, "m", "a container under a counter top's outline, its top at most this far below, is in its kitchenette", 0.0, 3.0),
       real_param("min_depth", 0.05, "m", "a container measured shallower has no depth", 0.0, 1.0),
       real_param("surface_match_height", 0.05, "m", "a surface of the scans this close to a plane's top, overlapping it, is that plane", 0.0, 1.0),
       real_param("table_min_height", 0.5, "m", "a surface of the scans with no container under it is a table this high above the floor", 0.0, 10.0),
       real_param("table_max_height", 1.0, "m", "and at most this high (higher or lower: a shelf)", 0.0, 10.0),
       real_param("table_min_depth", 0.45, "m", "and at least this deep across (a shelf board is shallower)", 0.0, 10.0),
       integer_param("timepoint", 0, "s", "unix time of the recording (KnowRob's timepoint_<seconds>; 0: unknown)", 0, 4102444800)}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace sm = semap::semantic_map;
    const auto& c = ctx.config();
    sm::Params params;
    params.snap_distance = c.real("snap_distance");
    params.front_thickness = c.real("front_thickness");
    params.surface_thickness = c.real("surface_thickness");
    params.fridge_min_height = c.real("fridge_min_height");
    params.knob_reach = c.real("knob_reach");
    params.kitchenette_reach = c.real("kitchenette_reach");
    params.min_depth = c.real("min_depth");
    params.surface_match_height = c.real("surface_match_height");
    params.table_min_height = c.real("table_min_height");
    params.table_max_height = c.real("table_max_height");
    params.table_min_depth = c.real("table_min_depth");
    params.timepoint = c.integer("timepoint");
    if (!ctx.has_input("planes") && !ctx.has_input("fixtures") && !ctx.has_input("fronts") && !ctx.has_input("articulation") && !ctx.has_input("surfaces"))
      throw semap::InputError("semap-map", "nothing to make a map of (give --in planes=, fixtures=, fronts=, articulation=, surfaces=)");
    std::optional<semap::planes::PlaneSet> planes;
    std::optional<semap::fixtures::FixtureSet> fixtures;
    std::optional<std::vector<semap::fronts::Hypothesis>> hypotheses;
    std::optional<std::vector<sm::Opening>> openings;
    if (ctx.has_input("planes")) planes = semap::planes::read_plane_set(ctx.input("planes"));
    if (ctx.has_input("fixtures")) fixtures = semap::fixtures::read_fixture_set(ctx.input("fixtures"));
    if (ctx.has_input("fronts")) hypotheses = semap::fronts::read_hypotheses(ctx.input("fronts"));
    if (ctx.has_input("articulation")) openings = sm::read_openings(ctx.input("articulation"));
    std::optional<semap::surfaces::SurfaceFile> surfaces;
    if (ctx.has_input("surfaces")) {
      surfaces = semap::surfaces::read_surface_file(ctx.input("surfaces"));
      if (surfaces->single_cloud) throw semap::InputError(ctx.input("surfaces").string(), "holds the surfaces of one cloud in its own frame, not of the map's scans");
    }
    // Indices between the files must agree: a fixture's plane, a hypothesis' plane and fixtures.
    const std::size_t plane_count = planes ? planes->planes.size() : 0;
    if (fixtures && planes) {
      if (fixtures->cloud_points != planes->cloud_points)
        throw semap::InputError(ctx.input("fixtures").string(), "was found in another cloud than the planes");
      for (const auto& h : fixtures->handles)
        if (h.front < 0 || std::size_t(h.front) >= plane_count) throw semap::InputError(ctx.input("fixtures").string(), "a handle's front plane is not in the planes file");
      for (const auto& k : fixtures->knobs)
        if (k.front < 0 || std::size_t(k.front) >= plane_count) throw semap::InputError(ctx.input("fixtures").string(), "a knob's front plane is not in the planes file");
    }
    if (hypotheses) {
      const std::size_t fixture_count = fixtures ? fixtures->handles.size() + fixtures->knobs.size() : 0;
      for (const auto& h : *hypotheses) {
        if (planes && (h.plane < 0 || std::size_t(h.plane) >= plane_count))
          throw semap::InputError(ctx.input("fronts").string(), "a hypothesis' plane is not in the planes file");
        if (fixtures)
          for (int f : h.fixtures)
            if (f < 0 || std::size_t(f) >= fixture_count) throw semap::InputError(ctx.input("fronts").string(), "a hypothesis' fixture is not in the fixtures file");
      }
    }
    sm::Inputs inputs;
    inputs.planes = planes ? &*planes : nullptr;
    inputs.fixtures = fixtures ? &*fixtures : nullptr;
    inputs.hypotheses = hypotheses ? &*hypotheses : nullptr;
    inputs.openings = openings ? &*openings : nullptr;
    inputs.surfaces = surfaces ? &*surfaces : nullptr;
    const sm::SemanticMap map = sm::assemble_map(inputs, params);
    auto& log = semap::log();
    std::map<std::string, int> counts;
    for (const auto& o : map.objects) ++counts[sm::to_string(o.type)];
    std::string summary;
    for (const auto& [type, n] : counts) summary += (summary.empty() ? "" : ", ") + std::to_string(n) + " " + type;
    log.info("{} objects: {}", map.objects.size(), summary.empty() ? "none" : summary);
    for (const auto& line : map.missing) log.info("missing: {}", line);
    ctx.write_hdf5("map", "map", 1, [&](semap::H5File& file) { sm::write_semantic_map(file, map); });
  });
}
