#include "semap/common/provenance.hpp"

#include <toml++/toml.h>

#include <sstream>

#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hash.hpp"
#include "semap/common/hdf5.hpp"
#include "semap_code_version.h"  // generated at every build (cmake/code_version.cmake)

namespace semap {
namespace fs = std::filesystem;

std::string code_version() { return SEMAP_CODE_VERSION; }

fs::path sidecar_path(const fs::path& artifact) {
  if (fs::is_directory(artifact)) return artifact / "provenance.toml";  // a folder artifact describes itself
  return fs::path(artifact.string() + ".provenance.toml");
}

bool is_hdf5_path(const fs::path& artifact) {
  const auto ext = artifact.extension();
  return ext == ".h5" || ext == ".hdf5";
}

namespace {

std::string encode_inputs(const std::vector<InputRecord>& inputs) {
  std::string out;
  for (const auto& in : inputs) out += in.name + "\t" + in.path + "\t" + in.sha256 + "\n";
  return out;
}

std::vector<InputRecord> decode_inputs(const std::string& text) {
  std::vector<InputRecord> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto a = line.find('\t'), b = line.rfind('\t');
    if (a == std::string::npos || a == b) continue;
    out.push_back({line.substr(0, a), line.substr(a + 1, b - a - 1), line.substr(b + 1)});
  }
  return out;
}

}  // namespace

std::string encode_sidecar(const Provenance& p) {
  toml::table table{{"artifact_type", p.artifact_type},
                    {"schema_version", p.schema_version},
                    {"stage", p.stage},
                    {"code_version", p.code_version},
                    {"config", p.config},
                    {"config_hash", p.config_hash},
                    {"seed", std::int64_t(p.seed)},
                    {"threads", p.threads},
                    {"artifact_sha256", p.artifact_sha256}};
  toml::array inputs;
  for (const auto& in : p.inputs) inputs.push_back(toml::table{{"name", in.name}, {"path", in.path}, {"sha256", in.sha256}});
  table.insert("inputs", std::move(inputs));
  if (!p.files.empty()) {
    toml::array files;
    for (const auto& f : p.files) files.push_back(f);
    table.insert("files", std::move(files));
  }
  std::ostringstream out;
  out << "# semap provenance of " << p.artifact_type << "\n" << table << "\n";
  return out.str();
}

void write_provenance(H5File& file, const Provenance& p) {
  file.set_attribute("/", "artifact_type", p.artifact_type);
  file.set_attribute("/", "schema_version", p.schema_version);
  file.set_attribute("/", "stage", p.stage);
  file.set_attribute("/", "code_version", p.code_version);
  file.set_attribute("/", "config", p.config);
  file.set_attribute("/", "config_hash", p.config_hash);
  file.set_attribute("/", "seed", std::int64_t(p.seed));
  file.set_attribute("/", "threads", p.threads);
  file.set_attribute("/", "inputs", encode_inputs(p.inputs));
}

std::optional<Provenance> read_provenance(const fs::path& artifact) {
  try {
    if (!fs::exists(artifact)) return std::nullopt;
    Provenance p;
    if (is_hdf5_path(artifact)) {
      const H5File file = H5File::open_read(artifact);
      p.artifact_type = file.string_attribute("/", "artifact_type");
      p.schema_version = file.integer_attribute("/", "schema_version");
      p.stage = file.string_attribute("/", "stage");
      p.code_version = file.string_attribute("/", "code_version");
      p.config = file.string_attribute("/", "config");
      p.config_hash = file.string_attribute("/", "config_hash");
      p.seed = std::uint64_t(file.integer_attribute("/", "seed"));
      p.threads = file.integer_attribute("/", "threads");
      p.inputs = decode_inputs(file.string_attribute("/", "inputs"));
      // The file's own hash cannot be inside it: its sidecar holds it, as for every other file.
      if (const fs::path sidecar = sidecar_path(artifact); fs::is_regular_file(sidecar))
        p.artifact_sha256 = toml::parse_file(sidecar.string())["artifact_sha256"].value_or(std::string());
      return p;
    }
    const fs::path sidecar = sidecar_path(artifact);
    if (!fs::is_regular_file(sidecar)) return std::nullopt;
    const toml::table t = toml::parse_file(sidecar.string());
    p.artifact_type = t["artifact_type"].value_or(std::string());
    p.schema_version = t["schema_version"].value_or(std::int64_t(0));
    p.stage = t["stage"].value_or(std::string());
    p.code_version = t["code_version"].value_or(std::string());
    p.config = t["config"].value_or(std::string());
    p.config_hash = t["config_hash"].value_or(std::string());
    p.seed = std::uint64_t(t["seed"].value_or(std::int64_t(0)));
    p.threads = t["threads"].value_or(std::int64_t(0));
    p.artifact_sha256 = t["artifact_sha256"].value_or(std::string());
    if (const auto* inputs = t["inputs"].as_array()) {
      for (const auto& node : *inputs) {
        const auto* in = node.as_table();
        if (!in) continue;
        p.inputs.push_back({(*in)["name"].value_or(std::string()), (*in)["path"].value_or(std::string()),
                            (*in)["sha256"].value_or(std::string())});
      }
    }
    if (const auto* files = t["files"].as_array())
      for (const auto& node : *files)
        if (const auto* f = node.as_string()) p.files.push_back(f->get());
    return p;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void check_artifact_type(const fs::path& artifact, const H5File& file, const std::string& artifact_type,
                         std::int64_t max_schema_version) {
  if (!file.has_attribute("/", "artifact_type"))
    throw InputError(artifact.string(), "not a semap artifact (no artifact_type attribute)");
  const std::string type = file.string_attribute("/", "artifact_type");
  if (type != artifact_type) throw InputError(artifact.string(), "is a " + type + ", expected a " + artifact_type);
  const std::int64_t version = file.integer_attribute("/", "schema_version");
  if (version > max_schema_version)
    throw InputError(artifact.string(), artifact_type + " schema version " + std::to_string(version) +
                                            " is newer than this build reads (" + std::to_string(max_schema_version) + ")");
}

}  // namespace semap
