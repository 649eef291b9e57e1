#include "pipeline.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <set>

#include "semap/common/error.hpp"

namespace semap::runner {
namespace fs = std::filesystem;

namespace {

std::string line_of(const toml::node& node) {
  const auto line = node.source().begin.line;
  return line > 0 ? "line " + std::to_string(line) + ": " : "";
}

void only_keys(const std::string& file, const toml::table& table, const std::set<std::string>& allowed, const std::string& where) {
  for (const auto& [key, node] : table) {
    if (!allowed.count(std::string(key.str()))) {
      std::string known;
      for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
      throw InputError(file, line_of(node) + "unknown key '" + std::string(key.str()) + "' in " + where + " (known: " + known + ")");
    }
  }
}

std::string expand(const std::string& text, const Placeholders& placeholders, const std::string& file) {
  std::string out = text;
  if (const auto at = out.find("{dataset}"); at != std::string::npos) {
    if (placeholders.dataset.empty()) throw InputError(file, "path '" + text + "' uses {dataset} but no --dataset was given");
    out.replace(at, std::string("{dataset}").size(), placeholders.dataset.string());
  }
  // {pipeline}: the folder of the pipeline file, for inputs that ship with the project.
  if (const auto at = out.find("{pipeline}"); at != std::string::npos)
    out.replace(at, std::string("{pipeline}").size(), fs::absolute(file).parent_path().string());
  return fs::path(out).lexically_normal().string();
}

std::string string_value(const std::string& file, const toml::node& node, const std::string& what) {
  if (!node.is_string()) throw InputError(file, line_of(node) + what + " must be a string");
  return *node.value<std::string>();
}

Step parse_step(const std::string& file, const toml::table& table, const Placeholders& placeholders, const fs::path& folder) {
  only_keys(file, table, {"name", "stage", "config", "in", "out", "set", "seed"}, "[[steps]]");
  Step step;
  if (!table.contains("stage")) throw InputError(file, line_of(table) + "a step has no stage");
  step.stage = string_value(file, *table.get("stage"), "stage");
  step.name = table.contains("name") ? string_value(file, *table.get("name"), "name") : step.stage;
  if (const auto* in = table.get("in")) {
    if (!in->is_table()) throw InputError(file, line_of(*in) + "in of step " + step.name + " must be a table");
    for (const auto& [key, node] : *in->as_table()) {
      auto& paths = step.inputs[std::string(key.str())];
      if (const auto* list = node.as_array()) {
        for (const auto& item : *list) paths.push_back(expand(string_value(file, item, "input path"), placeholders, file));
      } else {
        paths.push_back(expand(string_value(file, node, "input path"), placeholders, file));
      }
    }
  }
  if (const auto* out = table.get("out")) {
    if (!out->is_table()) throw InputError(file, line_of(*out) + "out of step " + step.name + " must be a table");
    for (const auto& [key, node] : *out->as_table())
      step.outputs[std::string(key.str())] = expand(string_value(file, node, "output path"), placeholders, file);
  }
  if (step.outputs.empty()) throw InputError(file, line_of(table) + "step " + step.name + " has no outputs");
  if (const auto* sets = table.get("set")) {
    if (!sets->is_array()) throw InputError(file, line_of(*sets) + "set of step " + step.name + " must be an array of \"key=value\"");
    for (const auto& item : *sets->as_array()) step.sets.push_back(string_value(file, item, "set entry"));
  }
  if (const auto* config = table.get("config")) {
    step.config = (folder / string_value(file, *config, "config")).lexically_normal();
    if (!fs::is_regular_file(*step.config)) throw InputError(file, line_of(*config) + "config " + step.config->string() + " not found");
  }
  if (const auto* seed = table.get("seed")) {
    if (!seed->is_integer() || *seed->value<std::int64_t>() < 0) throw InputError(file, line_of(*seed) + "seed must be a non-negative integer");
    step.seed = std::uint64_t(*seed->value<std::int64_t>());
  }
  return step;
}

}  // namespace

std::vector<std::vector<std::size_t>> dependencies(const Pipeline& pipeline) {
  std::map<std::string, std::size_t> producer;
  for (std::size_t i = 0; i < pipeline.steps.size(); ++i)
    for (const auto& [name, path] : pipeline.steps[i].outputs) producer[path] = i;
  std::vector<std::vector<std::size_t>> deps(pipeline.steps.size());
  for (std::size_t i = 0; i < pipeline.steps.size(); ++i) {
    for (const auto& [name, paths] : pipeline.steps[i].inputs)
      for (const auto& path : paths)
        if (const auto it = producer.find(path); it != producer.end() && it->second != i) deps[i].push_back(it->second);
    std::sort(deps[i].begin(), deps[i].end());
    deps[i].erase(std::unique(deps[i].begin(), deps[i].end()), deps[i].end());
  }
  return deps;
}

Pipeline load_pipeline(const fs::path& path, const Placeholders& placeholders) {
  const std::string file = path.string();
  if (!fs::is_regular_file(path)) throw InputError(file, "pipeline file not found");
  toml::table root;
  try {
    root = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    throw InputError(file, "line " + std::to_string(e.source().begin.line) + ": " + one_line(std::string(e.description())));
  }
  only_keys(file, root, {"pipeline", "steps"}, "the pipeline file");
  Pipeline pipeline;
  pipeline.file = fs::absolute(path);
  pipeline.name = path.stem().string();
  if (const auto* head = root["pipeline"].as_table()) {
    only_keys(file, *head, {"name", "config", "description", "report"}, "[pipeline]");
    if (const auto* name = head->get("name")) pipeline.name = string_value(file, *name, "name");
    if (const auto* report = head->get("report")) pipeline.report = string_value(file, *report, "report");
    if (const auto* config = head->get("config")) {
      pipeline.config = (pipeline.file.parent_path() / string_value(file, *config, "config")).lexically_normal();
      if (!fs::is_regular_file(*pipeline.config)) throw InputError(file, "config " + pipeline.config->string() + " not found");
    }
  }
  const auto* steps = root["steps"].as_array();
  if (!steps || steps->empty()) throw InputError(file, "no [[steps]]");
  std::vector<Step> parsed;
  std::set<std::string> names, outputs;
  for (const auto& node : *steps) {
    if (!node.is_table()) throw InputError(file, line_of(node) + "each entry of steps must be a table");
    Step step = parse_step(file, *node.as_table(), placeholders, pipeline.file.parent_path());
    if (!names.insert(step.name).second) throw InputError(file, "two steps are named " + step.name);
    for (const auto& [name, out] : step.outputs)
      if (!outputs.insert(out).second) throw InputError(file, "output " + out + " is made by two steps");
    parsed.push_back(std::move(step));
  }

  // Kahn's algorithm; among ready steps the file's order wins, so the order is stable.
  Pipeline unordered = pipeline;
  unordered.steps = parsed;
  const auto deps = dependencies(unordered);
  std::vector<bool> placed(parsed.size(), false);
  for (std::size_t round = 0; round < parsed.size(); ++round) {
    bool progressed = false;
    for (std::size_t i = 0; i < parsed.size() && !progressed; ++i) {
      if (placed[i]) continue;
      if (std::all_of(deps[i].begin(), deps[i].end(), [&](std::size_t d) { return placed[d]; })) {
        placed[i] = true;
        pipeline.steps.push_back(parsed[i]);
        progressed = true;
      }
    }
    if (!progressed) {
      std::string cycle;
      for (std::size_t i = 0; i < parsed.size(); ++i)
        if (!placed[i]) cycle += (cycle.empty() ? "" : ", ") + parsed[i].name;
      throw InputError(file, "steps depend on each other in a cycle: " + cycle);
    }
  }
  return pipeline;
}

std::vector<bool> upstream_of(const Pipeline& pipeline, const std::string& target) {
  const auto deps = dependencies(pipeline);
  std::vector<bool> needed(pipeline.steps.size(), false);
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < pipeline.steps.size(); ++i)
    if (pipeline.steps[i].name == target) todo.push_back(i);
  if (todo.empty()) throw InputError("--until", "no step named " + target);
  while (!todo.empty()) {
    const std::size_t i = todo.back();
    todo.pop_back();
    if (needed[i]) continue;
    needed[i] = true;
    for (auto d : deps[i]) todo.push_back(d);
  }
  return needed;
}

void apply_overrides(Pipeline& pipeline, const std::vector<std::string>& sets) {
  for (const auto& set : sets) {
    const auto dot = set.find('.'), eq = set.find('=');
    if (dot == std::string::npos || eq == std::string::npos || dot > eq || dot == 0)
      throw InputError("--set", "'" + set + "' is not section.key=value (the section names the stage it is for)");
    const std::string section = set.substr(0, dot);
    bool used = false;
    for (auto& step : pipeline.steps) {
      std::string own = step.stage;
      std::replace(own.begin(), own.end(), '-', '_');
      if (own == section) step.sets.push_back(set), used = true;
    }
    if (!used) throw InputError("--set", "no step of " + pipeline.file.string() + " runs a stage with section [" + section + "]");
  }
}

}  // namespace semap::runner
