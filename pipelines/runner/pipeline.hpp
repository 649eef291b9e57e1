#pragma once
// Pipeline files (pipelines/*.toml): which stages run on which files. The graph comes from
// the steps' inputs and outputs: a step depends on the steps that make its inputs.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace semap::runner {

struct Step {
  std::string name;   // unique in the pipeline; defaults to the stage
  std::string stage;  // runs executable semap-<stage>
  std::map<std::string, std::vector<std::string>> inputs;  // input name -> paths
  std::map<std::string, std::string> outputs;              // output name -> path
  std::vector<std::string> sets;                           // --set overrides
  std::optional<std::uint64_t> seed;                       // else the runner's --seed
  std::optional<std::filesystem::path> config;             // absolute; else the pipeline's
};

struct Pipeline {
  std::string name;
  std::filesystem::path file;
  std::optional<std::filesystem::path> config;  // absolute
  std::string report;                            // the run's HTML report, relative to the output folder ("": none)
  std::vector<Step> steps;                       // in topological order after plan()
};

struct Placeholders {
  std::filesystem::path dataset;  // {dataset}; {pipeline} is always the pipeline file's folder
};

// Parses and validates the file (unknown keys, duplicate names or outputs, cycles: InputError
// naming the file), expands placeholders and orders the steps so each follows its inputs.
Pipeline load_pipeline(const std::filesystem::path& file, const Placeholders& placeholders);

// Indices (into pipeline.steps) of the steps each step depends on.
std::vector<std::vector<std::size_t>> dependencies(const Pipeline& pipeline);

// The steps needed for `target` (it and everything upstream of it).
std::vector<bool> upstream_of(const Pipeline& pipeline, const std::string& target);

// The runner's --set section.key=value, appended to every step of that section's stage (after
// the step's own, so it wins): InputError for a setting without a section, or one no step reads.
void apply_overrides(Pipeline& pipeline, const std::vector<std::string>& sets);

}  // namespace semap::runner
