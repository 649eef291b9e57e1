#include "semap/common/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "semap/common/error.hpp"
#include "semap/common/hash.hpp"

namespace semap {
namespace {

const ParamSpec* find_spec(const std::vector<ParamSpec>& specs, const std::string& name) {
  for (const auto& spec : specs) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

std::string known_keys(const std::vector<ParamSpec>& specs) {
  std::string out;
  for (const auto& spec : specs) out += (out.empty() ? "" : ", ") + spec.name;
  return out.empty() ? "none" : out;
}

std::string where(const toml::node& node) {
  const auto line = node.source().begin.line;
  return line > 0 ? "line " + std::to_string(line) + ": " : "";
}

// Converts a TOML node to the declared type and checks its range; `origin` is the file (or
// "--set") that the error message names.
ParamValue convert(const toml::node& node, const ParamSpec& spec, const std::string& key, const std::string& origin) {
  const std::string prefix = where(node) + key;
  auto bad_type = [&]() -> InputError {
    return InputError(origin, prefix + " must be " + (spec.type == ParamType::Integer ? "an integer"
                                                      : spec.type == ParamType::Real  ? "a number"
                                                      : spec.type == ParamType::Boolean ? "true or false"
                                                                                      : "a string"));
  };
  // Numbers in messages are spelt as the parameter's type: "0", not "0.0", for integers.
  auto number = [&](double v) {
    return spec.type == ParamType::Integer ? format_value(ParamValue(std::int64_t(v))) : format_value(ParamValue(v));
  };
  // `given` is the value as the user wrote it (an integer stays exact: 2^63-1 is no double).
  auto check_range = [&](double v, const std::string& given) {
    if (!std::isfinite(v)) throw InputError(origin, prefix + " must be finite");
    if (spec.min && v < *spec.min) throw InputError(origin, prefix + " = " + given + " is below the minimum " + number(*spec.min));
    if (spec.max && v > *spec.max) throw InputError(origin, prefix + " = " + given + " is above the maximum " + number(*spec.max));
    if (spec.smallest_on && v != 0 && v < *spec.smallest_on)
      throw InputError(origin, prefix + " = " + given + ": 0 turns it off, any other value must be at least " + number(*spec.smallest_on) +
                                   " (" + spec.bound_reason + ")");
  };
  switch (spec.type) {
    case ParamType::Integer: {
      if (!node.is_integer()) throw bad_type();
      const std::int64_t v = *node.value<std::int64_t>();
      check_range(double(v), std::to_string(v));
      return v;
    }
    case ParamType::Real: {
      if (!node.is_number()) throw bad_type();
      const double v = *node.value<double>();
      check_range(v, format_value(ParamValue(v)));
      return v;
    }
    case ParamType::Boolean:
      if (!node.is_boolean()) throw bad_type();
      return *node.value<bool>();
    case ParamType::String: {
      if (!node.is_string()) throw bad_type();
      std::string v = *node.value<std::string>();
      if (!spec.choices.empty() && std::find(spec.choices.begin(), spec.choices.end(), v) == spec.choices.end()) {
        std::string allowed;
        for (const auto& c : spec.choices) allowed += (allowed.empty() ? "" : ", ") + c;
        throw InputError(origin, prefix + " = \"" + v + "\" is not one of: " + allowed);
      }
      return v;
    }
  }
  throw InternalError("unhandled parameter type");
}

}  // namespace

ParamSpec integer_param(std::string name, std::int64_t def, std::string unit, std::string description,
                        std::optional<double> min, std::optional<double> max) {
  return {std::move(name), ParamType::Integer, def, std::move(unit), std::move(description), min, max, {}};
}
ParamSpec real_param(std::string name, double def, std::string unit, std::string description,
                     std::optional<double> min, std::optional<double> max) {
  return {std::move(name), ParamType::Real, def, std::move(unit), std::move(description), min, max, {}};
}
ParamSpec off_or_at_least(ParamSpec spec, double smallest, std::string reason) {
  spec.smallest_on = smallest;
  spec.bound_reason = std::move(reason);
  return spec;
}
ParamSpec bool_param(std::string name, bool def, std::string description) {
  return {std::move(name), ParamType::Boolean, def, "", std::move(description), std::nullopt, std::nullopt, {}};
}
ParamSpec choice_param(std::string name, std::string def, std::vector<std::string> choices, std::string description) {
  return {std::move(name), ParamType::String, std::move(def), "", std::move(description),
          std::nullopt, std::nullopt, std::move(choices)};
}

std::string to_string(ParamType type) {
  switch (type) {
    case ParamType::Integer: return "integer";
    case ParamType::Real: return "real";
    case ParamType::Boolean: return "boolean";
    case ParamType::String: return "string";
  }
  return "?";
}

std::string format_value(const ParamValue& value) {
  if (const auto* i = std::get_if<std::int64_t>(&value)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&value)) {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, *d);  // shortest round trip
    std::string text(buffer, result.ptr);
    if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
    return text;
  }
  if (const auto* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  std::string out = "\"";
  for (const char c : std::get<std::string>(value)) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (std::uint8_t(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", unsigned(c));
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

Config::Config(std::string section, std::vector<ParamSpec> specs, std::vector<ParamValue> values)
    : section_(std::move(section)), specs_(std::move(specs)), values_(std::move(values)) {}

const ParamValue& Config::value(const std::string& name, ParamType expected) const {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    if (specs_[i].name == name) {
      if (specs_[i].type != expected) throw InternalError("parameter " + name + " read as the wrong type");
      return values_[i];
    }
  }
  throw InternalError("stage reads undeclared parameter " + section_ + "." + name);
}

std::int64_t Config::integer(const std::string& name) const {
  return std::get<std::int64_t>(value(name, ParamType::Integer));
}
double Config::real(const std::string& name) const { return std::get<double>(value(name, ParamType::Real)); }
bool Config::boolean(const std::string& name) const { return std::get<bool>(value(name, ParamType::Boolean)); }
const std::string& Config::string(const std::string& name) const {
  return std::get<std::string>(value(name, ParamType::String));
}

std::string Config::canonical_toml() const {
  std::string out = "[" + section_ + "]\n";
  for (std::size_t i = 0; i < specs_.size(); ++i) out += specs_[i].name + " = " + format_value(values_[i]) + "\n";
  return out;
}

std::string Config::hash() const { return sha256_hex(canonical_toml()); }

const std::vector<std::string>& known_config_sections() {
  // Every stage's section, including stages of the design still to come, so one config file
  // can hold a whole pipeline's parameters.
  static const std::vector<std::string> sections = {
      "generate_cloud", "simulate", "colorize", "preprocess", "register", "octree", "nbv",
      "planes", "fixtures", "fronts", "interact", "surfaces", "slam", "map", "export", "query", "evaluate", "explore", "import"};
  return sections;
}

Config load_config(const std::optional<std::filesystem::path>& file, const std::string& section,
                   const std::vector<ParamSpec>& specs, const std::vector<std::string>& overrides) {
  std::vector<ParamValue> values;
  for (const auto& spec : specs) values.push_back(spec.default_value);
  auto assign = [&](const std::string& name, const toml::node& node, const std::string& origin) {
    const ParamSpec* spec = find_spec(specs, name);
    if (!spec) {
      throw InputError(origin, where(node) + "unknown key " + section + "." + name + " (known: " + known_keys(specs) + ")");
    }
    values[std::size_t(spec - specs.data())] = convert(node, *spec, section + "." + name, origin);
  };

  if (file) {
    const std::string origin = file->string();
    if (!std::filesystem::is_regular_file(*file)) throw InputError(origin, "config file not found");
    toml::table root;
    try {
      root = toml::parse_file(file->string());
    } catch (const toml::parse_error& e) {
      throw InputError(origin, "line " + std::to_string(e.source().begin.line) + ": " +
                                   one_line(std::string(e.description())));
    }
    const auto& sections = known_config_sections();
    for (const auto& [key, node] : root) {
      const std::string name(key.str());
      if (!node.is_table()) throw InputError(origin, where(node) + "key " + name + " is outside any [section]");
      if (name != section && std::find(sections.begin(), sections.end(), name) == sections.end())
        throw InputError(origin, where(node) + "unknown section [" + name + "]");
    }
    if (const toml::table* own = root[section].as_table()) {
      for (const auto& [key, node] : *own) assign(std::string(key.str()), node, origin);
    }
  }

  for (const auto& text : overrides) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--set", "'" + text + "' is not key=value");
    std::string key = text.substr(0, eq);
    const std::string raw = text.substr(eq + 1);
    if (const auto dot = key.find('.'); dot != std::string::npos) {
      if (key.substr(0, dot) != section)
        throw InputError("--set", key + " is not a parameter of this stage (its section is [" + section + "])");
      key = key.substr(dot + 1);
    }
    const ParamSpec* spec = find_spec(specs, key);
    if (!spec) throw InputError("--set", "unknown key " + section + "." + key + " (known: " + known_keys(specs) + ")");
    toml::table parsed;
    try {
      parsed = toml::parse("value = " + raw);
    } catch (const toml::parse_error&) {
      // A bare word is the natural way to give a string on a command line.
      parsed = toml::table{{"value", raw}};
    }
    const toml::node* node = parsed.get("value");
    if (spec->type == ParamType::String && !node->is_string()) {
      parsed = toml::table{{"value", raw}};
      node = parsed.get("value");
    }
    assign(key, *node, "--set");
  }
  return Config(section, specs, std::move(values));
}

}  // namespace semap
