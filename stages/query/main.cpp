// semap-query: class queries with subclass reasoning and the paper's three relation queries
// over the semantic map (Blodow et al. VII-A), as a table and as JSON.
#include "query.hpp"

#include "semap/common/error.hpp"
#include "semap/common/log.hpp"
#include "semap/common/stage.hpp"

namespace {

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "query",
      "answers over the semantic map: objects of a class and its subclasses; doors with two or more handles, containers with a handle "
      "and a knob, counter tops versus tables",
      {{"map", "map", "semap-map's map"}},
      {{"table", "query_table", "Markdown: the answers", false}, {"answers", "query_answers", "JSON: the answers (stable keys)", false}},
      {choice_param("class", "", {}, "a class to list with its subclasses (StorageConstruct, Drawer, HorizontalSurface, ...; empty: none)"),
       real_param("below_reach", 1.0, "m", "a storage construct whose top is at most this far under a surface is below it", 0.0, 5.0),
       real_param("margin", 0.05, "m", "its centre lies within the surface's outline grown by this", 0.0, 1.0)}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace q = semap::query;
    const auto& c = ctx.config();
    const std::string asked = c.string("class");
    if (!asked.empty()) semap::semantic_map::superclass(asked);  // an unknown class is bad input, before any work
    if (!ctx.has_output("table") && !ctx.has_output("answers"))
      throw semap::InputError(ctx.input("map").string(), "nothing to write (give --out table= or answers=)");
    q::Params params;
    params.below_reach = c.real("below_reach");
    params.margin = c.real("margin");
    const auto map = semap::semantic_map::read_semantic_map(ctx.input("map"));
    const auto answers = q::answer(map, asked, params);
    semap::log().info("{} doors with two or more handles, {} containers with a handle and a knob, {} horizontal surfaces{}",
                      answers.doors_with_several_handles.size(), answers.containers_with_handle_and_knob.size(), answers.surfaces.size(),
                      asked.empty() ? "" : ", " + std::to_string(answers.of_class.size()) + " objects of class " + asked);
    if (ctx.has_output("table")) ctx.write_bytes("table", q::to_table(map, answers), "query_table", 1);
    if (ctx.has_output("answers")) ctx.write_bytes("answers", q::to_json(map, answers).dump(1) + "\n", "query_answers", 1);
  });
}
