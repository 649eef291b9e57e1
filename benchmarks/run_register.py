"""Registration benchmarks, all in one run on this machine, into benchmarks/results/register.md:
1. the pairwise kernel: semap's planar ICP against PCL's IterativeClosestPoint and Open3D's
   registration_icp on one pair of default-density scans (bench_register), and how large an
   odometry error every method of register.method recovers from;
2. the paper's job: 13 scans of about 120 000 points registered into one map by
   semap-register's algorithm and by PCL's and Open3D's ICP used as their tutorials do, same
   scans, same guesses (bench_register_job), as ratios of medians with accuracy beside them;
3. the stage end to end (semap-register's wall seconds from the runner's manifest) for every
   variant of pipelines/registration_sweep.toml at three odometry error levels, with the
   comparison table the pipeline writes.
Usage: /usr/bin/python3 benchmarks/run_register.py [--build build] [--repetitions 3] [--skip-sweep]"""
import argparse
import datetime
import json
import os
import subprocess
import sys
from pathlib import Path

from bench_common import ROOT, benchmark_rows, forced_step_timing, machine

BAR_CM, BAR_DEG = 1.0, 0.2


def args_of(run_name):
    name, *rest = run_name.replace("/real_time", "").split("/")
    return name, dict(p.split(":") for p in rest if ":" in p)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--skip-sweep", action="store_true", help="leave out part 3 (about 15 minutes)")
    args = parser.parse_args()
    bin_dir = Path(args.build) / "bin"
    lines = ["# Registration benchmarks", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_register.py --repetitions {args.repetitions}`", "- medians of the repetitions; 2 threads unless said", ""]

    # 1. The pair kernel and the recovery of every method.
    rows = benchmark_rows(bin_dir / "bench_register", args.repetitions, benchmark_filter="planar_icp|pcl_icp|open3d_icp")
    lines += ["## 1. One pair of scans", "",
              "Two simulated scans of the default kitchen at default density (about 121 000 points each, 0.95 m and 52 degrees apart),",
              "preprocessed (normals, curvature; voxel grid where given); the guess off by the given translation (diagonal) and yaw.", "",
              "| method | threads | guess error | voxel | source points | ms per pair | final error |", "|---|---|---|---|---|---|---|"]
    names = {"planar_icp": "semap planar ICP (x, y, yaw)", "pcl_icp": "PCL IterativeClosestPoint (6-DoF, 30 it., 0.5 m)",
             "open3d_icp": "Open3D registration_icp point-to-plane (30 it., 0.5 m)"}
    for b in rows:
        method, p = args_of(b["run_name"])
        lines.append(f"| {names[method]} | {p['threads']} | {p['cm']} cm / {p['deg']} deg | {p['voxel_mm']} mm | {b['points']:.0f} | "
                     f"{b['real_time']:.0f} | {b['err_cm'] * 10:.2f} mm / {b['err_deg']:.3f} deg |")
    recovery = benchmark_rows(bin_dir / "bench_register", 1, benchmark_filter="recovery")
    methods = ["planar_icp", "icp", "point_to_plane", "gicp"]
    table = {}
    for b in recovery:
        _, p = args_of(b["run_name"])
        table.setdefault(methods[int(p["method"])], []).append((int(p["cm"]), int(p["deg"]), b))
    lines += ["", "### Largest odometry error each method recovers from", "",
              "The same pair sampled to 7 cm (semap-register's default), every method through semap-register's pairwise interface",
              "(start distance 1.5 m halved down to 10 cm); recovered = final error under 1 cm and 0.2 degrees.", "",
              "| method | " + " | ".join(f"{cm} cm / {deg} deg" for cm, deg, _ in table["planar_icp"]) + " | largest recovered |",
              "|---|" + "---|" * (len(table["planar_icp"]) + 1)]
    for m in methods:
        cells, largest = [], "none"
        for cm, deg, b in table[m]:
            ok = b["err_cm"] < BAR_CM and b["err_deg"] < BAR_DEG
            cells.append(f"{b['err_cm']:.2f} cm / {b['err_deg']:.3f} deg{'' if ok else ' (no)'}")
            if ok:
                largest = f"{cm} cm / {deg} deg"
        lines.append(f"| {m} | " + " | ".join(cells) + f" | {largest} |")

    # 2. The paper's job: 13 scans.
    sweep = ["build/bin/semap-run", "pipelines/registration_sweep.toml"]
    subprocess.run(sweep + ["--until", "preprocess_5cm"], cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
    env = dict(os.environ, SEMAP_BENCH_DATASET=str(ROOT / "runs/registration_sweep/odometry-5cm"))
    job = benchmark_rows(bin_dir / "bench_register_job", args.repetitions, env=env)
    lines += ["", "## 2. The paper's job: 13 scans into one map", "",
              "The default kitchen scanned from 13 poses (`runs/registration_sweep/odometry-5cm`: odometry 5 cm / 2 degrees off",
              "per pose, each turn in place 0.5 degrees off), preprocessed at full resolution; every run starts from the same scans",
              "and guesses, file reading not timed. Peers: each scan from its guess to the voxelised map of the scans before it,",
              "coarse to fine (correspondences to 0.5, 0.25, 0.1 m, the given iterations at each). Error: map-from-scan relative",
              f"to the first scan against the truth. Bar: median under {BAR_CM} cm and {BAR_DEG} degrees.", "",
              "| run | threads | voxel | iterations per level | seconds | error cm median / worst | deg median / worst | meets the bar |",
              "|---|---|---|---|---|---|---|---|"]
    label = {"semap_register": "semap-register (planar ICP)", "pcl_icp_job": "PCL IterativeClosestPoint",
             "pcl_icp_normals_job": "PCL IterativeClosestPointWithNormals", "open3d_job": "Open3D registration_icp point-to-plane"}
    results = []
    for b in job:
        name, p = args_of(b["run_name"])
        ok = b["err_cm_median"] < BAR_CM and b["err_deg_median"] < BAR_DEG
        results.append((name, p, b["real_time"] / 1000, ok, b))
        extra = f" (pose graph {'on' if p.get('pose_graph') == '1' else 'off'})" if name == "semap_register" else ""
        lines.append(f"| {label[name]}{extra} | {p['threads']} | {p.get('voxel_mm', '70')} mm | {p.get('icp_it', 'to convergence')} | "
                     f"{b['real_time'] / 1000:.2f} | {b['err_cm_median']:.2f} / {b['err_cm_worst']:.2f} | {b['err_deg_median']:.3f} / "
                     f"{b['err_deg_worst']:.3f} | {'yes' if ok else 'no'} |")
    ours = [r for r in results if r[0] == "semap_register" and r[1]["threads"] == "2" and r[1]["pose_graph"] == "1"][0]
    lines += ["", f"Ratios against semap-register with its pose graph at 2 threads ({ours[2]:.2f} s, {ours[4]['err_cm_median']:.2f} cm / "
              f"{ours[4]['err_deg_median']:.3f} deg median): each peer's fastest configuration that meets the bar, or, where none does,",
              "its most accurate one.", "", "| peer | configuration | seconds | times semap's | meets the bar |", "|---|---|---|---|---|"]
    for name in ["pcl_icp_job", "pcl_icp_normals_job", "open3d_job"]:
        mine = [r for r in results if r[0] == name]
        if not mine:
            continue
        meeting = [r for r in mine if r[3]]
        pick = min(meeting, key=lambda r: r[2]) if meeting else min(mine, key=lambda r: r[4]["err_cm_median"])
        lines.append(f"| {label[name]} | voxel {pick[1]['voxel_mm']} mm, {pick[1]['icp_it']} it. | {pick[2]:.2f} | {pick[2] / ours[2]:.1f} | "
                     f"{'yes' if pick[3] else 'no'} |")

    # 3. The stage end to end, every variant, three noise levels.
    if not args.skip_sweep:
        subprocess.run(sweep, cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
        manifest = json.loads((ROOT / "runs/registration_sweep/manifest.json").read_text())
        seconds = {s["name"]: s.get("wall_seconds") for s in manifest["steps"]}
        # Time every planar variant again on a quiet machine; PCL's take minutes: their first run's time stands.
        for step in [s for s in seconds if s.startswith("planar_icp")]:
            seconds[step], _ = forced_step_timing(sweep, ROOT / "runs/registration_sweep", step, 2, args.repetitions)
        lines += ["", "## 3. semap-register end to end: every variant at three odometry error levels", "",
                  "`build/bin/semap-run pipelines/registration_sweep.toml` (13 scans, three datasets differing only in the",
                  "odometry error); the table is the pipeline's own (`runs/registration_sweep/comparison.md`); stage wall seconds",
                  "(reading, registration, writing) from the runner's manifest, planar variants as medians of forced reruns.", "",
                  "| step | stage seconds |", "|---|---|"]
        for step, s in seconds.items():
            if s is not None and any(step.startswith(v) for v in ("planar_icp", "icp", "point_to_plane", "gicp")):
                lines.append(f"| {step} | {s:.2f} |")
        comparison = (ROOT / "runs/registration_sweep/comparison.md").read_text().splitlines()
        lines += [""] + [line for line in comparison if line.startswith("|")]
    path = ROOT / "benchmarks/results/register.md"
    path.write_text("\n".join(lines) + "\n")
    print(path.read_text())


if __name__ == "__main__":
    sys.exit(main())
