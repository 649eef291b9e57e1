// semap-run: runs a pipeline file's stages as subprocesses, skipping those whose outputs are
// up to date (their recorded config and input hashes still match), and writes a manifest.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <iostream>
#include <optional>
#include <set>

#include "pipeline.hpp"
#include "snakemake.hpp"
#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hash.hpp"
#include "semap/common/signals.hpp"
#include "semap/common/stage.hpp"
#include "semap/common/subprocess.hpp"
#include "semap/common/threads.hpp"

namespace fs = std::filesystem;
using semap::runner::Pipeline;
using semap::runner::Step;

namespace {

struct Options {
  fs::path pipeline_file;
  fs::path dataset;
  fs::path out;
  bool dry_run = false;
  std::vector<std::string> force;
  std::string until;
  fs::path export_snakemake;
  int threads = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> sets;  // --set section.key=value for every step of that stage
};

fs::path find_stage(const std::string& stage) {
  const std::string program = "semap-" + stage;
  const fs::path beside = semap::executable_directory() / program;
  if (fs::exists(beside)) return beside;
  if (const char* path = std::getenv("PATH")) {
    std::string dirs = path;
    for (std::size_t start = 0; start <= dirs.size();) {
      const auto end = std::min(dirs.find(':', start), dirs.size());
      const fs::path candidate = fs::path(dirs.substr(start, end - start)) / program;
      if (!dirs.substr(start, end - start).empty() && fs::exists(candidate)) return candidate;
      start = end + 1;
    }
  }
  return {};
}

std::vector<std::string> command_for(const Step& step, const fs::path& exe, const Pipeline& pipeline, const Options& options) {
  std::vector<std::string> argv = {exe.string()};
  if (const auto& config = step.config ? step.config : pipeline.config) argv.insert(argv.end(), {"--config", config->string()});
  for (const auto& s : step.sets) argv.insert(argv.end(), {"--set", s});
  for (const auto& [name, paths] : step.inputs)
    for (const auto& p : paths) argv.insert(argv.end(), {"--in", name + "=" + p});
  for (const auto& [name, p] : step.outputs) argv.insert(argv.end(), {"--out", name + "=" + p});
  argv.insert(argv.end(), {"--threads", std::to_string(options.threads), "--seed", std::to_string(step.seed.value_or(options.seed))});
  return argv;
}

// A command line a POSIX shell runs as it is: words with anything but [A-Za-z0-9_./=:,+-@%]
// in single quotes, a quote inside as '\'' (the manifest's commands are replayed by hand).
std::string shell_join(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) {
    const bool plain = !a.empty() && a.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-@%") == std::string::npos;
    std::string quoted = "'";
    for (const char c : a) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += (out.empty() ? "" : " ") + (plain ? a : quoted + "'");
  }
  return out;
}

// One runner at a time in a run folder: the second says who holds it. flock is released by
// the kernel when its holder dies, however it dies, so a killed runner never leaves it held.
class RunFolderLock {
 public:
  RunFolderLock(const fs::path& folder, const std::string& pipeline) {
    const fs::path file = folder / ".semap-run.lock";
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw semap::InputError(folder.string(), std::string("cannot lock the run folder: ") + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      std::string holder(256, '\0');
      const ssize_t n = ::pread(fd_, holder.data(), holder.size(), 0);
      holder.resize(n > 0 ? std::size_t(n) : 0);
      while (!holder.empty() && holder.back() == '\n') holder.pop_back();
      ::close(fd_);
      throw semap::InputError(folder.string(), "is in use by another semap-run (" + (holder.empty() ? std::string("pid unknown") : holder) +
                                                   "); wait for it to end or choose another --out");
    }
    const std::string me = "pid " + std::to_string(::getpid()) + ", pipeline " + pipeline + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != ssize_t(me.size())) {
      // the lock holds all the same; only the message a second runner shows is poorer
    }
  }
  ~RunFolderLock() { ::close(fd_); }
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;

 private:
  int fd_ = -1;
};

// A step's outputs as the manifest lists them, before (or without) their hashes.
nlohmann::json declared_outputs(const Step& step) {
  nlohmann::json outputs = nlohmann::json::object();
  for (const auto& [name, p] : step.outputs) outputs[name] = {{"path", p}, {"sha256", ""}};
  return outputs;
}

// Asks the stage itself whether its outputs still match this invocation.
std::pair<bool, std::string> stage_status(const std::vector<std::string>& argv, const fs::path& out_dir) {
  std::vector<std::string> status = argv;
  status.push_back("--status");
  semap::ProcessOptions options;
  options.working_directory = out_dir;
  options.capture_output = true;
  const auto result = semap::run_process(status, options);
  if (result.exit_code != 0) {
    const std::string message = semap::one_line(result.stderr_text);
    if (result.exit_code == semap::kExitBadInput) throw semap::InputError("", message);
    throw semap::InternalError(message.empty() ? "status check failed" : message);
  }
  const auto answer = nlohmann::json::parse(result.stdout_text);
  return {answer.at("up_to_date").get<bool>(), answer.at("reason").get<std::string>()};
}

// The pipeline as a Snakefile over many runs (datasets), instead of running it.
int export_snakemake(const Options& options) {
  Pipeline pipeline = semap::runner::load_pipeline(options.pipeline_file, {fs::path(semap::runner::kDatasetToken)});
  semap::runner::apply_overrides(pipeline, options.sets);
  semap::runner::SnakemakeOptions snake;
  for (const auto& step : pipeline.steps) {
    snake.executables.push_back(fs::absolute(find_stage(step.stage)));
    if (find_stage(step.stage).empty())
      throw semap::InputError(pipeline.file.string(), "step " + step.name + ": no executable semap-" + step.stage + " beside semap-run or on PATH");
  }
  snake.threads = options.threads;
  snake.seed = options.seed;
  snake.out = fs::absolute(options.out.empty() ? fs::path("runs") : options.out);
  semap::write_file_atomically(options.export_snakemake, semap::runner::snakefile(pipeline, snake));
  std::fprintf(stderr, "semap-run: wrote %s (%zu rules; runs under %s/<run>)\n", options.export_snakemake.string().c_str(), pipeline.steps.size(),
               snake.out.string().c_str());
  return semap::kExitOk;
}

int run(const Options& options) {
  if (!options.export_snakemake.empty()) return export_snakemake(options);
  Pipeline pipeline = semap::runner::load_pipeline(options.pipeline_file, {options.dataset.empty() ? fs::path() : fs::absolute(options.dataset)});
  semap::runner::apply_overrides(pipeline, options.sets);
  const fs::path out_dir = options.out.empty() ? fs::path("runs") / pipeline.name : options.out;
  std::vector<bool> selected(pipeline.steps.size(), true);
  if (!options.until.empty()) selected = semap::runner::upstream_of(pipeline, options.until);
  std::set<std::string> forced(options.force.begin(), options.force.end());
  for (const auto& f : forced) {
    if (std::none_of(pipeline.steps.begin(), pipeline.steps.end(), [&](const Step& s) { return s.name == f; }))
      throw semap::InputError("--force", "no step named " + f);
  }
  std::vector<fs::path> executables;
  for (const auto& step : pipeline.steps) {
    executables.push_back(find_stage(step.stage));
    if (executables.back().empty())
      throw semap::InputError(pipeline.file.string(), "step " + step.name + ": no executable semap-" + step.stage + " beside semap-run or on PATH");
  }
  // Inputs no step makes must exist before anything runs.
  std::set<std::string> produced;
  for (const auto& step : pipeline.steps)
    for (const auto& [n, p] : step.outputs) produced.insert(p);
  for (std::size_t i = 0; i < pipeline.steps.size(); ++i) {
    if (!selected[i]) continue;
    for (const auto& [name, paths] : pipeline.steps[i].inputs)
      for (const auto& p : paths)
        if (!produced.count(p) && !fs::exists(fs::path(p).is_absolute() ? fs::path(p) : out_dir / p))
          throw semap::InputError(p, "input " + name + " of step " + pipeline.steps[i].name + " not found (relative paths are taken from " + out_dir.string() + ")");
  }
  std::error_code made;
  fs::create_directories(out_dir, made);
  if (made) throw semap::InputError(out_dir.string(), "cannot create the run folder: " + made.message());
  std::optional<RunFolderLock> lock;
  if (!options.dry_run) {
    lock.emplace(out_dir, pipeline.name);
    // Temporaries of stages that died by SIGKILL, where no step will write again.
    semap::remove_dead_temporaries(out_dir);
  }

  nlohmann::json manifest = {{"pipeline", pipeline.name}, {"pipeline_file", pipeline.file.string()},
                             {"out", fs::absolute(out_dir).string()}, {"threads", options.threads}, {"seed", options.seed},
                             {"dry_run", options.dry_run}, {"steps", nlohmann::json::array()}};
  const fs::path manifest_path = out_dir / "manifest.json";
  // Steps that are up to date keep the timings of their last run (the report shows them).
  std::map<std::string, nlohmann::json> last_run;
  if (std::ifstream previous{manifest_path}) {
    // A manifest that is not the runner's (edited, cut) only loses the earlier timings.
    const auto old = nlohmann::json::parse(previous, nullptr, false);
    if (!old.is_object() && !old.is_discarded())
      std::fprintf(stderr, "semap-run: %s is not a manifest; the timings of earlier runs are dropped\n", manifest_path.string().c_str());
    if (old.is_discarded())
      std::fprintf(stderr, "semap-run: %s is not valid JSON; the timings of earlier runs are dropped\n", manifest_path.string().c_str());
    try {
      if (old.is_object() && old.contains("steps") && old.at("steps").is_array())
        for (const auto& s : old.at("steps")) {
          if (!s.is_object() || !s.contains("name") || !s.at("name").is_string()) continue;
          if (s.contains("wall_seconds") && s.value("status", "") == "ran")
            last_run[s.at("name").get<std::string>()] = {{"wall_seconds", s.at("wall_seconds").get<double>()},
                                                         {"cpu_seconds", s.value("cpu_seconds", 0.0)},
                                                         {"peak_rss_mb", s.value("peak_rss_mb", 0.0)}};
          else if (s.contains("last_run") && s.at("last_run").is_object())
            last_run[s.at("name").get<std::string>()] = s.at("last_run");
        }
    } catch (const nlohmann::json::exception&) {
      std::fprintf(stderr, "semap-run: %s holds values of the wrong kind; the timings of earlier runs are dropped\n",
                   manifest_path.string().c_str());
      last_run.clear();
    }
  }
  auto save_manifest = [&] {
    if (!options.dry_run) semap::write_file_atomically(manifest_path, manifest.dump(2) + "\n");
  };

  // After step i failed: it and every selected step after it, marked as not run and why, so the
  // report says what failed and lists what is missing.
  auto stop_after = [&](std::size_t i, nlohmann::json entry) {
    entry["outputs"] = declared_outputs(pipeline.steps[i]);
    manifest["steps"].push_back(entry);
    for (std::size_t j = i + 1; j < pipeline.steps.size(); ++j)
      if (selected[j])
        manifest["steps"].push_back({{"name", pipeline.steps[j].name}, {"stage", pipeline.steps[j].stage}, {"status", "not_run"},
                                     {"reason", "step " + pipeline.steps[i].name + " failed"}, {"outputs", declared_outputs(pipeline.steps[j])}});
    save_manifest();
    std::fprintf(stderr, "semap-run: stopped: step %s failed (exit code %d)\n", pipeline.steps[i].name.c_str(), entry.value("exit_code", -1));
  };
  const auto deps = semap::runner::dependencies(pipeline);
  std::vector<bool> will_run(pipeline.steps.size(), false);
  int exit_code = semap::kExitOk;
  for (std::size_t i = 0; i < pipeline.steps.size(); ++i) {
    const Step& step = pipeline.steps[i];
    if (!selected[i]) continue;
    const auto argv = command_for(step, executables[i], pipeline, options);
    nlohmann::json entry = {{"name", step.name}, {"stage", step.stage}, {"command", shell_join(argv)}};
    std::string reason;
    for (auto d : deps[i])
      if (will_run[d] && options.dry_run) reason = "upstream step " + pipeline.steps[d].name + " runs";
    if (forced.count(step.name)) reason = "forced";
    // A stage that refuses its command line (a bad config, a bad input) is a failed step: the run
    // stops there, and the report says so.
    std::optional<std::pair<int, std::string>> refused;
    if (reason.empty()) {
      try {
        const auto [fresh, why] = stage_status(argv, out_dir);
        reason = fresh ? "" : why;
      } catch (const semap::InputError& e) {
        if (options.dry_run) throw;
        refused.emplace(semap::kExitBadInput, e.what());
      } catch (const semap::InternalError& e) {
        if (options.dry_run) throw;
        refused.emplace(semap::kExitInternal, e.what());
      }
    }
    if (refused) {
      std::fprintf(stderr, "semap-run: error: %s\n", refused->second.c_str());
      exit_code = refused->first;
      entry["status"] = "failed";
      entry["exit_code"] = refused->first;
      entry["error"] = refused->second;
      stop_after(i, entry);
      break;
    }
    will_run[i] = !reason.empty();
    if (!will_run[i]) {
      std::fprintf(stderr, "semap-run: %-14s up to date, skipped\n", step.name.c_str());
      entry["status"] = "skipped";
      if (const auto it = last_run.find(step.name); it != last_run.end()) entry["last_run"] = it->second;
    } else if (options.dry_run) {
      std::fprintf(stderr, "semap-run: %-14s would run (%s)\n  %s\n", step.name.c_str(), reason.c_str(), shell_join(argv).c_str());
      entry["status"] = "would_run";
      entry["reason"] = reason;
    } else {
      std::fprintf(stderr, "semap-run: %-14s running (%s)\n", step.name.c_str(), reason.c_str());
      semap::ProcessOptions process;
      process.working_directory = out_dir;
      const auto result = semap::run_process(argv, process);
      entry["reason"] = reason;
      entry["exit_code"] = result.exit_code;
      entry["wall_seconds"] = result.wall_seconds;
      entry["cpu_seconds"] = result.cpu_seconds;
      entry["peak_rss_mb"] = result.peak_rss_mb;
      if (result.signal) entry["signal"] = result.signal;
      entry["status"] = result.exit_code == 0 ? "ran" : "failed";
      std::fprintf(stderr, "semap-run: %-14s %s in %.2f s (cpu %.2f s, peak %.0f MB)\n", step.name.c_str(),
                   result.exit_code == 0 ? "done" : "FAILED", result.wall_seconds, result.cpu_seconds, result.peak_rss_mb);
      if (result.exit_code != 0) {
        exit_code = result.exit_code == semap::kExitBadInput ? semap::kExitBadInput : semap::kExitInternal;
        stop_after(i, entry);
        break;
      }
    }
    if (!options.dry_run) {
      nlohmann::json outputs = nlohmann::json::object();
      for (const auto& [name, p] : step.outputs) {
        const fs::path full = fs::path(p).is_absolute() ? fs::path(p) : out_dir / p;
        outputs[name] = {{"path", p}, {"sha256", fs::exists(full) ? semap::content_hash(full) : ""}};
      }
      entry["outputs"] = outputs;
    }
    manifest["steps"].push_back(entry);
    save_manifest();
  }
  if (!options.dry_run) {
    semap::remove_dead_temporaries(out_dir);
    if (exit_code == semap::kExitOk) std::fprintf(stderr, "semap-run: done; outputs and manifest.json in %s\n", out_dir.string().c_str());
  }
  // The report of the whole run, from the manifest just written: cheap, so made every time, after
  // a failed step too (it says which failed and what did not run).
  if (!options.dry_run && !pipeline.report.empty()) {
    const fs::path evaluate = find_stage("evaluate");
    if (evaluate.empty()) throw semap::InputError(pipeline.file.string(), "a report needs semap-evaluate beside semap-run or on PATH");
    const fs::path report = fs::absolute(out_dir / pipeline.report);
    fs::path metrics = report;
    metrics.replace_extension(".json");
    semap::ProcessOptions process;
    process.working_directory = out_dir;
    process.capture_output = true;
    const auto result = semap::run_process({evaluate.string(), "--in", "manifest=" + fs::absolute(manifest_path).string(), "--out", "report=" + report.string(),
                                            "--out", "metrics=" + metrics.string(), "--threads", std::to_string(options.threads)},
                                           process);
    if (result.exit_code != 0) {
      std::string last = result.stderr_text;  // the stage's own one-line error comes last
      while (!last.empty() && last.back() == '\n') last.pop_back();
      std::fprintf(stderr, "semap-run: the report failed: %s\n", last.substr(last.rfind('\n') + 1).c_str());
      if (exit_code != semap::kExitOk) return exit_code;  // the step's failure is the one to report
      return result.exit_code == semap::kExitBadInput ? semap::kExitBadInput : semap::kExitInternal;
    }
    std::fprintf(stderr, "semap-run: report: %s\n", report.string().c_str());
  }
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  semap::clean_up_on_termination_signals();
  CLI::App app("semap-run: run a semap pipeline file (see pipelines/)", "semap-run");
  Options options;
  std::string pipeline_file, dataset, out;
  app.add_option("pipeline", pipeline_file, "pipeline file (TOML)")->required();
  app.add_option("--dataset", dataset, "dataset folder, substituted for {dataset} in the pipeline's paths");
  app.add_option("--out", out, "output folder (default runs/<pipeline name>); relative paths in the pipeline are taken from it");
  app.add_flag("--dry-run", options.dry_run, "say which steps would run and why, run none");
  app.add_option("--set", options.sets, "section.key=value for every step of that section's stage, after the steps' own (repeatable)")->take_all();
  app.add_option("--force", options.force, "run this step even if up to date (repeatable)")->take_all();
  app.add_option("--until", options.until, "run only this step and the steps it depends on");
  app.add_option("--threads", options.threads, "threads per stage (default: all cores)")->check(CLI::Range(0, 1024));
  std::string seed_text = "0";
  app.add_option("--seed", seed_text, "seed for steps that do not set their own (default 0)");
  std::string snakefile;
  app.add_option("--export-snakemake", snakefile,
                 "write the pipeline as a Snakefile over many runs (config: runs = {name: dataset}, out = folder) instead of running it");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "semap-run: command line: %s (see --help)\n", e.what());
    return semap::kExitBadInput;
  }
  options.pipeline_file = pipeline_file;
  options.dataset = dataset;
  options.out = out;
  options.export_snakemake = snakefile;
  if (options.threads <= 0) options.threads = semap::hardware_threads();
  try {
    options.seed = semap::parse_seed(seed_text);
    return run(options);
  } catch (const semap::InputError& e) {
    std::fprintf(stderr, "semap-run: error: %s\n", semap::one_line(e.what()).c_str());
    return semap::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "semap-run: internal error: %s\n", semap::one_line(e.what()).c_str());
    return semap::kExitInternal;
  }
}
