#!/usr/bin/env python3
"""Load (issue 12): the large generated kitchen through the whole job (pipelines/load_large.toml)
with every step's wall time and peak memory from the runner's manifest, then the memory budget:
the octree's estimate against its measured peak at several resolutions, and the refusal of a job
that would not fit under a memory limit. Writes benchmarks/results/load.md.

Usage: /usr/bin/python3 benchmarks/run_load.py [--out runs/load_large] [--threads 2]
"""
import argparse
import datetime
import json
import os
import re
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_common import ROOT, machine, step_timing  # noqa: E402

BIN = ROOT / "build" / "bin"


def run_job(out, threads):
    subprocess.run([str(BIN / "semap-run"), str(ROOT / "pipelines/load_large.toml"), "--out", str(out), "--threads", str(threads)],
                   check=True)
    return json.loads((Path(out) / "manifest.json").read_text())


def step_of(manifest, name):
    return [s for s in manifest["steps"] if s["name"] == name][0]


def octree_at(out, command, resolution, env_extra=None):
    """The octree step's command at another resolution into a scratch output: (exit code, peak MB,
    estimate MB from the log, stderr)."""
    scratch = Path(out) / "load_scratch"
    scratch.mkdir(exist_ok=True)
    cmd = re.sub(r"octree=\S+", f"octree={scratch}/map_{resolution}.ot", command)
    cmd = re.sub(r"labels=\S+", f"labels={scratch}/labels_{resolution}.h5", cmd)
    env = dict(os.environ, **(env_extra or {}))
    wrapped = f"/usr/bin/time -f 'PEAK_KB %M' {cmd} --set resolution={resolution}"
    r = subprocess.run(["/bin/sh", "-c", wrapped], cwd=out, env=env, capture_output=True, text=True)
    peak = re.search(r"PEAK_KB (\d+)", r.stderr)
    estimate = re.search(r"octree memory estimate ([\d.]+) MB", r.stderr)
    return r.returncode, int(peak.group(1)) / 1024 if peak else float("nan"), float(estimate.group(1)) if estimate else float("nan"), r.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "runs/load_large"))
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    out = Path(args.out)
    manifest = run_job(out, args.threads)
    total = [0.0, 0.0]
    rows = []
    for s in manifest["steps"]:
        wall, cpu, peak = step_timing(s)
        rows.append(f"| {s['name']} | {s['stage']} | {wall:.1f} | {cpu:.1f} | {peak:.0f} |")
        total[0] += wall
        total[1] = max(total[1], peak)
    octree_cmd = step_of(manifest, "octree")["command"]
    budget = []
    for res in (0.10, 0.05, 0.02):  # 1 cm fits 23 GiB but takes a quarter of an hour: measured on the IAS kitchen in docs/hardening.md
        code, peak, estimate, _ = octree_at(out, octree_cmd, res)
        budget.append(f"| {res:.2f} | {code} | {estimate:.0f} | {peak:.0f} |")
    code, _, _, err = octree_at(out, octree_cmd, 0.01, {"SEMAP_MEMORY_LIMIT": "8G"})
    refusal = next((l for l in err.splitlines() if "error:" in l), "")
    text = f"""# Load: the large generated kitchen through the whole job

- date: {datetime.date.today().isoformat()}
- machine: {machine()}
- command: `/usr/bin/python3 benchmarks/run_load.py --threads {args.threads}` (`build/bin/semap-run pipelines/load_large.toml`)
- dataset: configs/datasets/kitchen-large.toml (9 x 7 m, 14 base units, 40 scan poses), every step of the main job but exploration

## Every step, from the runner's manifest

| step | stage | wall s | cpu s | peak MB |
|---|---|---|---|---|
{chr(10).join(rows)}

Sum of the steps' wall time {total[0]:.0f} s; the largest peak {total[1]:.0f} MB of the machine's 23 GiB.

## The octree's memory estimate against its peak

`semap-octree` estimates what insertion will hold (the dense log-odds grid over the rays' box and one
leaf per distinct voxel the rays cross, at most the box) and refuses the job when it exceeds what is
available (MemAvailable, the cgroup's headroom, `ulimit -v`, `SEMAP_MEMORY_LIMIT`). The octree step of
this run again at other resolutions (`/usr/bin/time` for the peak):

| resolution m | exit code | estimate MB | peak MB |
|---|---|---|---|
{chr(10).join(budget)}

At 1 cm under `SEMAP_MEMORY_LIMIT=8G`: exit code {code}, `{refusal}`
"""
    (ROOT / "benchmarks/results/load.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
