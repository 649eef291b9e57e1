// semap-export: the semantic map as OWL-DL (RDF/XML, KnowRob's vocabulary), URDF and JSON
// (Blodow et al. VI).
#include "export.hpp"

#include <cctype>

#include "semap/common/error.hpp"
#include "semap/common/log.hpp"
#include "semap/common/stage.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "export",
      "the semantic map as OWL-DL for KnowRob (RDF/XML), URDF for simulators, JSON",
      {{"map", "map", "semap-map's map"}},
      {{"owl", "map_owl", "RDF/XML: KnowRob individuals with sizes, parts, joints and poses", false},
       {"urdf", "map_urdf", "URDF: a link per object with its box, fixed, prismatic and revolute joints", false},
       {"json", "map_json", "JSON: every object with its fields, parts and joint; what is missing", false}},
      {choice_param("name", "semap_map", {}, "the map's name: the OWL ontology's and the URDF robot's (letters, digits, _)")}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace ex = semap::map_export;
    const std::string name = ctx.config().string("name");
    if (name.empty() || name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != std::string::npos ||
        std::isdigit(static_cast<unsigned char>(name[0])))
      throw semap::InputError("export.name", "'" + name + "' is not a name of letters, digits and _ starting with a letter");
    if (!ctx.has_output("owl") && !ctx.has_output("urdf") && !ctx.has_output("json"))
      throw semap::InputError(ctx.input("map").string(), "nothing to write (give --out owl=, urdf= or json=)");
    const auto map = semap::semantic_map::read_semantic_map(ctx.input("map"));
    if (ctx.has_output("owl")) ctx.write_bytes("owl", ex::to_owl(map, name), "map_owl", 1);
    if (ctx.has_output("urdf")) ctx.write_bytes("urdf", ex::to_urdf(map, name), "map_urdf", 1);
    if (ctx.has_output("json")) ctx.write_bytes("json", ex::to_json(map), "map_json", 1);
    semap::log().info("{} objects exported", map.objects.size());
  });
}
