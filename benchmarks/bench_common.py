"""Shared by the benchmark scripts: machine facts, Google Benchmark medians, runner timings."""
import json
import os
import statistics
import platform
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def machine():
    model = "unknown"
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            model = line.split(":", 1)[1].strip()
            break
    mem = int(Path("/proc/meminfo").read_text().split()[1]) // (1024 * 1024)
    return f"{model}, {os.cpu_count()} cores, {mem} GiB, {platform.system()} {platform.release()}"


def benchmark_rows(binary, repetitions, env=None, benchmark_filter=None):
    """The rows of a Google Benchmark binary's JSON: the medians of the repetitions, or with one
    repetition (no aggregates) the runs themselves; counters are keys of each row."""
    argv = [str(binary), f"--benchmark_repetitions={repetitions}", "--benchmark_report_aggregates_only=true", "--benchmark_format=json"]
    if benchmark_filter:
        argv.append(f"--benchmark_filter={benchmark_filter}")
    rows = json.loads(subprocess.run(argv, check=True, capture_output=True, text=True, env=env).stdout)["benchmarks"]
    medians = [b for b in rows if b.get("aggregate_name") == "median"]
    return medians or [b for b in rows if b.get("run_type") == "iteration"]


def kernel_medians(binary, repetitions):
    """Median real time (ms) per benchmark name ("semap_raycast/2") of a Google Benchmark binary."""
    return {b["run_name"].replace("/real_time", ""): b["real_time"] for b in benchmark_rows(binary, repetitions)}


def step_seconds(run_dir, step):
    """Wall seconds of one step in a semap-run manifest."""
    manifest = json.loads((Path(run_dir) / "manifest.json").read_text())
    return [s for s in manifest["steps"] if s["name"] == step][0]


def step_timing(entry):
    """(wall s, cpu s, peak MB) of a manifest step entry, from its last run when it was up to date."""
    src = entry if "wall_seconds" in entry else entry.get("last_run", {})
    return src.get("wall_seconds", float("nan")), src.get("cpu_seconds", float("nan")), src.get("peak_rss_mb", float("nan"))


def step_wall_seconds(run_dir, step):
    """A step's wall seconds from the manifest, from its last run when it was up to date."""
    return step_timing(step_seconds(run_dir, step))[0]


def forced_step_timing(runner, run_dir, step, threads, repetitions):
    """Runs `runner` (a semap-run command line) with the step forced, `repetitions` times:
    (median wall seconds, largest peak memory in MB) of that step from the manifest."""
    seconds, memory = [], []
    for _ in range(repetitions):
        subprocess.run(list(runner) + ["--threads", str(threads), "--force", step], check=True, stderr=subprocess.DEVNULL)
        entry = step_seconds(run_dir, step)
        seconds.append(entry["wall_seconds"])
        memory.append(entry["peak_rss_mb"])
    return statistics.median(seconds), max(memory)


def fetch_data(*targets):
    """Makefile.data targets (real data pinned by SHA-256), fetched or copied if missing."""
    for target in targets:
        subprocess.run(["make", "-s", "-f", "Makefile.data", target], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
