#!/usr/bin/env python3
"""The whole job's speed (issue 10): pipelines/blodow2011.toml on the default kitchen (26 scan
poses, every handle opened), simulation excluded. The first run simulates the dataset; every
repetition then removes every output but the dataset and runs the job again, so the runner finds
the dataset up to date and runs every other step. Per step: median wall and cpu seconds and the
largest peak memory from the runner's manifest; for the job: the sum of the steps' walls and the
runner's own end-to-end wall (status checks, hashing and the report included).
Writes benchmarks/results/job.md.

Usage: /usr/bin/python3 benchmarks/run_job.py [--repetitions 3] [--threads 2] [--out runs/job]
"""
import argparse
import datetime
import json
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_common import ROOT, machine, step_timing  # noqa: E402

PIPELINE = ROOT / "pipelines/blodow2011.toml"
DATASET = "kitchen-default"  # the simulate step's output, kept between repetitions
TARGET_SECONDS, TARGET_PEAK_MB = 30.0, 4096.0
PAPER_REGISTRATION_SECONDS = 360.0  # Blodow et al. 2011, section VII


def run_job(out, threads):
    """(end-to-end wall seconds, manifest) of one semap-run of the pipeline into `out`."""
    start = time.monotonic()
    subprocess.run([str(ROOT / "build/bin/semap-run"), str(PIPELINE), "--out", str(out), "--threads", str(threads)],
                   check=True, stderr=subprocess.DEVNULL)
    return time.monotonic() - start, json.loads((out / "manifest.json").read_text())


def keep_only_dataset(out):
    for entry in out.iterdir():
        if entry.name == DATASET:
            continue
        shutil.rmtree(entry) if entry.is_dir() else entry.unlink()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "runs/job"))
    args = ap.parse_args()
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)

    first_wall, first = run_job(out, args.threads)
    simulate_wall = step_timing([s for s in first["steps"] if s["name"] == "simulate"][0])[0]
    runs = []  # (end-to-end wall, {step: (wall, cpu, peak)})
    for _ in range(args.repetitions):
        keep_only_dataset(out)
        wall, manifest = run_job(out, args.threads)
        steps = {s["name"]: step_timing(s) for s in manifest["steps"] if s["status"] == "ran"}
        if "simulate" in steps:
            sys.exit("run_job.py: the dataset was simulated again; the repetition would not exclude simulation")
        runs.append((wall, steps))

    names = list(runs[0][1])
    rows, step_sums = [], [sum(t[0] for t in steps.values()) for _, steps in runs]
    for name in names:
        walls = [steps[name][0] for _, steps in runs]
        cpus = [steps[name][1] for _, steps in runs]
        peak = max(steps[name][2] for _, steps in runs)
        rows.append((name, statistics.median(walls), statistics.median(cpus), peak))
    end_to_end = statistics.median(w for w, _ in runs)
    steps_total = statistics.median(step_sums)
    peak = max(r[3] for r in rows)
    slowest = max(rows, key=lambda r: r[1])
    register = [r for r in rows if r[0] == "register"][0][1]

    lines = [
        "# The whole job: blodow2011 on the default kitchen, simulation excluded",
        "",
        f"- date: {datetime.date.today().isoformat()}",
        f"- machine: {machine()}",
        f"- command: `/usr/bin/python3 benchmarks/run_job.py --repetitions {args.repetitions} --threads {args.threads}`",
        f"- job: `build/bin/semap-run pipelines/blodow2011.toml` (26 scan poses of about 120 000 points, the UTM-30LX preset, every handle opened); "
        f"the dataset simulated once ({simulate_wall:.1f} s, first run {first_wall:.1f} s end to end), then {args.repetitions} runs "
        "with every output but the dataset removed",
        "",
        "## The job",
        "",
        "| measure | value | target |",
        "|---|---|---|",
        f"| sum of the steps' walls (median of {args.repetitions}) | {steps_total:.1f} s | under {TARGET_SECONDS:.0f} s: "
        f"{'met' if steps_total < TARGET_SECONDS else 'not met'} |",
        f"| the runner end to end (status checks, hashing, report) | {end_to_end:.1f} s | under {TARGET_SECONDS:.0f} s: "
        f"{'met' if end_to_end < TARGET_SECONDS else 'not met'} |",
        f"| largest peak memory of a step | {peak:.0f} MB | under {TARGET_PEAK_MB:.0f} MB: {'met' if peak < TARGET_PEAK_MB else 'not met'} |",
        f"| slowest step | {slowest[0]} ({slowest[1]:.1f} s) | |",
        f"| registration of the 26 scans | {register:.1f} s | the paper's registration: {PAPER_REGISTRATION_SECONDS:.0f} s |",
        "",
        "## Every step (median wall and cpu, largest peak)",
        "",
        "| step | wall s | cpu s | peak MB |",
        "|---|---|---|---|",
    ] + [f"| {n} | {w:.2f} | {c:.2f} | {p:.0f} |" for n, w, c, p in rows] + [
        "",
        "Each run's sum of walls: " + ", ".join(f"{s:.1f}" for s in step_sums) + " s; end to end: " +
        ", ".join(f"{w:.1f}" for w, _ in runs) + " s. The machine's speed varies by a quarter from one minute to the",
        "next (the same work measured 9.2 and 11.7 cpu seconds), so a single run can land either side of the target.",
        "",
    ]
    target = ROOT / "benchmarks/results/job.md"
    target.write_text("\n".join(lines))
    print(target.read_text())


if __name__ == "__main__":
    main()
