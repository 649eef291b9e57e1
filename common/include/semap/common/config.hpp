#pragma once
// Stage parameters: declared by each stage (name, type, default, unit, range), read from the
// stage's section of a TOML file, overridden by `--set section.key=value`, validated strictly
// (unknown keys, wrong types and out-of-range values name the key and the file).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace semap {

using ParamValue = std::variant<std::int64_t, double, bool, std::string>;

enum class ParamType { Integer, Real, Boolean, String };

struct ParamSpec {
  std::string name;
  ParamType type;
  ParamValue default_value;
  std::string unit;         // "m", "points", "" for dimensionless
  std::string description;  // one sentence for --help and the docs
  std::optional<double> min = std::nullopt;  // inclusive bounds for numbers
  std::optional<double> max = std::nullopt;
  std::vector<std::string> choices = {};     // allowed values for strings (empty: any)
  // A number that 0 turns off: any other value must be at least this (a voxel of 1e-30 m is
  // no setting anyone means: it keeps nothing), for the physical reason `bound_reason` gives.
  std::optional<double> smallest_on = std::nullopt;
  std::string bound_reason = {};
};

// `spec` where 0 turns the setting off and any other value is at least `smallest`, because
// `reason` ("below the laser's millimetre resolution"): shown in errors and --help.
ParamSpec off_or_at_least(ParamSpec spec, double smallest, std::string reason);

// Shorthands so stage definitions read as a table.
ParamSpec integer_param(std::string name, std::int64_t def, std::string unit, std::string description,
                        std::optional<double> min = std::nullopt, std::optional<double> max = std::nullopt);
ParamSpec real_param(std::string name, double def, std::string unit, std::string description,
                     std::optional<double> min = std::nullopt, std::optional<double> max = std::nullopt);
ParamSpec bool_param(std::string name, bool def, std::string description);
ParamSpec choice_param(std::string name, std::string def, std::vector<std::string> choices,
                       std::string description);

std::string to_string(ParamType type);
// TOML spelling of a value: 20, 0.05, true, "knn".
std::string format_value(const ParamValue& value);

// The resolved parameters of one stage.
class Config {
 public:
  Config(std::string section, std::vector<ParamSpec> specs, std::vector<ParamValue> values);

  const std::string& section() const { return section_; }
  std::int64_t integer(const std::string& name) const;
  double real(const std::string& name) const;
  bool boolean(const std::string& name) const;
  const std::string& string(const std::string& name) const;

  // "[section]\nkey = value\n..." in declaration order: what is logged, stored in
  // provenance and hashed.
  std::string canonical_toml() const;
  std::string hash() const;  // SHA-256 of canonical_toml()

 private:
  const ParamValue& value(const std::string& name, ParamType expected) const;
  std::string section_;
  std::vector<ParamSpec> specs_;
  std::vector<ParamValue> values_;
};

// The stage sections a config file may hold; any other top-level table is an error, so a
// misspelt section does not silently fall back to defaults.
const std::vector<std::string>& known_config_sections();

// Reads `section` from `file` (none: defaults only), then applies `overrides`
// ("section.key=value" or "key=value"). Throws InputError naming the file (or "--set")
// and the key.
Config load_config(const std::optional<std::filesystem::path>& file, const std::string& section,
                   const std::vector<ParamSpec>& specs, const std::vector<std::string>& overrides);

}  // namespace semap
