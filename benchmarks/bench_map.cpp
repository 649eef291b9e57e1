// The semantic map's kernels on a run's real inputs (SEMAP_RUN, default runs/quickstart:
// planes, fixtures, resolved fronts, articulation): assembling the map, the OWL and URDF
// exports and the paper's three queries. The peers, rapper and SWI-Prolog on the OWL file, are
// timed by run_map.py (they are programs, not libraries).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "assemble.hpp"
#include "export.hpp"
#include "query.hpp"

namespace {

using namespace semap;
namespace sm = semap::semantic_map;

struct RunInputs {
  planes::PlaneSet planes;
  fixtures::FixtureSet fixtures;
  std::vector<fronts::Hypothesis> hypotheses;
  std::vector<sm::Opening> openings;
  sm::Inputs inputs() const { return {&planes, &fixtures, &hypotheses, &openings}; }
};

const RunInputs& run_inputs() {
  static const RunInputs in = [] {
    const char* env = std::getenv("SEMAP_RUN");
    const std::filesystem::path run = env ? env : "runs/quickstart";
    RunInputs r;
    r.planes = planes::read_plane_set(run / "interpretation/planes.h5");
    r.fixtures = fixtures::read_fixture_set(run / "interpretation/fixtures.h5");
    r.hypotheses = fronts::read_hypotheses(run / "interaction/fronts.h5");
    r.openings = sm::read_openings(run / "interaction/articulation.h5");
    return r;
  }();
  return in;
}

void assemble(benchmark::State& state) {
  const auto in = run_inputs().inputs();
  for (auto _ : state) benchmark::DoNotOptimize(sm::assemble_map(in, sm::Params{}));
}

void owl(benchmark::State& state) {
  const auto map = sm::assemble_map(run_inputs().inputs(), sm::Params{});
  for (auto _ : state) benchmark::DoNotOptimize(map_export::to_owl(map, "semap_map"));
}

void urdf(benchmark::State& state) {
  const auto map = sm::assemble_map(run_inputs().inputs(), sm::Params{});
  for (auto _ : state) benchmark::DoNotOptimize(map_export::to_urdf(map, "semap_map"));
}

void queries(benchmark::State& state) {
  const auto map = sm::assemble_map(run_inputs().inputs(), sm::Params{});
  for (auto _ : state) benchmark::DoNotOptimize(query::answer(map, "StorageConstruct", query::Params{}));
}

BENCHMARK(assemble)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(owl)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(urdf)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(queries)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
