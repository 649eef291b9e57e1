#pragma once
// A pipeline as a Snakemake workflow over many runs: one rule per step, the run a wildcard,
// each run's dataset from the workflow's config, the same executables with the same command
// lines as semap-run (so the same artifacts, byte for byte, and the same skipping by hashes
// inside each stage). Snakemake's executors then take it to a cluster (docs/snakemake.md).
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline.hpp"

namespace semap::runner {

// What {dataset} was replaced with when the pipeline was loaded for export: the Snakefile puts
// each run's dataset there.
inline const char* kDatasetToken = "/@SEMAP_DATASET@";

struct SnakemakeOptions {
  std::vector<std::filesystem::path> executables;  // per step, absolute
  int threads = 1;                                 // per job (part of the artifacts' provenance)
  std::uint64_t seed = 0;                          // for steps without their own
  std::filesystem::path out;                       // default root of the runs' folders, absolute
};

std::string snakefile(const Pipeline& pipeline, const SnakemakeOptions& options);

}  // namespace semap::runner
