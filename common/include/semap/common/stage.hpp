#pragma once
// The stage contract shared by every semap-<stage> executable:
//   semap-<stage> [--config FILE] [--set key=value]... --in NAME=PATH... --out NAME=PATH...
//                 [--threads N] [--seed S] [--status] [--help]
// run_stage() parses the command line, loads and logs the config, caps the threads, calls
// the stage body, commits its outputs atomically and maps errors to exit codes.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "semap/common/atomic_file.hpp"
#include "semap/common/config.hpp"
#include "semap/common/output_target.hpp"
#include "semap/common/provenance.hpp"

namespace semap {

struct PointCloud;
class H5File;

struct PortSpec {
  std::string name;
  std::string artifact;  // artifact type ("preprocessed_scan"), see docs/artifacts.md
  std::string description;
  bool required = true;
  bool multiple = false;  // may be given several times (--in scan=a --in scan=b)
  OutputKind kind = OutputKind::File;  // outputs: what the path must be before the stage writes it
};

struct StageSpec {
  std::string name;     // "preprocess": executable semap-preprocess, config section [preprocess]
  std::string summary;  // one line for --help
  std::vector<PortSpec> inputs;
  std::vector<PortSpec> outputs;
  std::vector<ParamSpec> params;
  std::string section() const;  // name with '-' as '_'
};

class StageContext {
 public:
  StageContext(const StageSpec& spec, Config config, std::map<std::string, std::vector<std::filesystem::path>> inputs,
               std::map<std::string, std::filesystem::path> outputs, std::uint64_t seed, int threads);
  ~StageContext();

  const StageSpec& spec() const { return spec_; }
  const Config& config() const { return config_; }
  std::uint64_t seed() const { return seed_; }
  int threads() const { return threads_; }

  bool has_input(const std::string& name) const;
  const std::filesystem::path& input(const std::string& name) const;  // single-valued input
  const std::vector<std::filesystem::path>& inputs(const std::string& name) const;
  bool has_output(const std::string& name) const;  // optional outputs may not be asked for
  const std::filesystem::path& output(const std::string& name) const;

  // Provenance for an output of this stage (inputs hashed when the stage started).
  Provenance provenance(const std::string& artifact_type, std::int64_t schema_version) const;

  // Output writers: the bytes go to a temporary file now; commit() renames them all once the
  // stage body has returned, so a failing or killed stage leaves earlier outputs untouched.
  void write_cloud(const std::string& output_name, const PointCloud& cloud, const std::string& artifact_type,
                   std::int64_t schema_version);
  // Any other file artifact (a report, JSON): its bytes, with a provenance sidecar as for clouds.
  void write_bytes(const std::string& output_name, const std::string& bytes, const std::string& artifact_type,
                   std::int64_t schema_version);
  // `fill` writes the artifact's datasets; provenance is added as root attributes.
  void write_hdf5(const std::string& output_name, const std::string& artifact_type, std::int64_t schema_version,
                  const std::function<void(H5File&)>& fill);
  // A folder artifact (a dataset): `fill` writes files into the folder it is given; the
  // folder's provenance.toml is added, and the whole folder replaces the target on commit.
  void write_directory(const std::string& output_name, const std::string& artifact_type, std::int64_t schema_version,
                       const std::function<void(const std::filesystem::path&)>& fill);
  // A folder the stage filled in place (kept to resume in, not replaced on commit): its
  // provenance.toml, written once the folder is complete, so the runner can skip it next time.
  void describe_directory(const std::string& output_name, const std::string& artifact_type, std::int64_t schema_version);
  void commit();

  // Stages that take one file or a folder of them: true for --in single=FILE --out single=FILE,
  // false for --in folder=DIR --out folder=DIR; any other combination is an InputError.
  bool single_not_folder(const std::string& input_single, const std::string& input_folder, const std::string& output_single,
                         const std::string& output_folder) const;
  // The files in an input folder (its sub-folder `sub` when given) with this extension, sorted;
  // InputError when there are none.
  std::vector<std::filesystem::path> folder_files(const std::string& input_folder, const std::string& sub, const std::string& extension) const;

 private:
  const StageSpec& spec_;
  Config config_;
  std::map<std::string, std::vector<std::filesystem::path>> inputs_;
  std::map<std::string, std::filesystem::path> outputs_;
  std::vector<InputRecord> input_records_;
  std::uint64_t seed_;
  int threads_;
  std::vector<AtomicFile> pending_;
  std::vector<std::unique_ptr<AtomicDirectory>> pending_directories_;
};

// A --seed as the user typed it: a whole number from 0 to 2^64-1, else an InputError (CLI11
// would wrap "-1" to 2^64-1). The runner reads its --seed the same way.
std::uint64_t parse_seed(const std::string& text);

// Entry point for a stage's main(): returns the process exit code.
int run_stage(int argc, char** argv, const StageSpec& spec, const std::function<void(StageContext&)>& body);

// The stage's --help text: inputs, outputs, parameters with defaults and units.
std::string stage_help(const StageSpec& spec);

}  // namespace semap
