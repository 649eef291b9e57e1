"""Registration benchmark (work in progress: the pair kernel of issue 4): semap's planar ICP,
PCL's IterativeClosestPoint and Open3D's point-to-plane registration_icp on the same pair of
simulated default-density scans from the same wrong guesses; time per pair beside the error
reached. Writes benchmarks/results/register.md.
Usage: /usr/bin/python3 benchmarks/run_register.py [--build build] [--repetitions 3]"""
import argparse
import datetime
import json
import subprocess
import sys
from pathlib import Path

from bench_common import ROOT, machine


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    out = subprocess.run([str(Path(args.build) / "bin" / "bench_register"), f"--benchmark_repetitions={args.repetitions}",
                          "--benchmark_report_aggregates_only=true", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    rows = [b for b in json.loads(out)["benchmarks"] if b.get("aggregate_name") == "median"]
    lines = ["# Registration benchmark (work in progress: the pair kernel)", "",
             f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_register.py --repetitions {args.repetitions}`",
             "- data: two simulated scans of the default kitchen at default density (about 121 000 points each, 0.95 m and",
             "  52 degrees apart), preprocessed (normals, curvature; voxel grid where given); the guess is off by the given",
             "  translation (diagonal) and yaw; medians of the repetitions", "",
             "| method | threads | guess error | voxel | source points | ms per pair | final error |", "|---|---|---|---|---|---|---|"]
    names = {"planar_icp": "semap planar ICP (x, y, yaw)", "pcl_icp": "PCL IterativeClosestPoint (6-DoF, 30 it., 0.5 m)",
             "open3d_icp": "Open3D registration_icp point-to-plane (30 it., 0.5 m)"}
    for b in rows:
        method, *rest = b["run_name"].split("/")
        parts = dict(p.split(":") for p in rest if ":" in p)
        lines.append(f"| {names[method]} | {parts['threads']} | {parts['cm']} cm / {parts['deg']} deg | {parts['voxel_mm']} mm | "
                     f"{b['points']:.0f} | {b['real_time']:.0f} | {b['err_cm'] * 10:.2f} mm / {b['err_deg']:.3f} deg |")
    lines += ["", "The peers estimate all six degrees of freedom; the planar variant holds height, roll and pitch fixed, as the",
              "paper does. The peers' settings are not tuned yet (correspondences up to 0.5 m). Not yet here: the other variants,",
              "the local (sweep) step, the pose graph, the 13-scan job and the issue's speed targets over a whole dataset."]
    path = ROOT / "benchmarks/results/register.md"
    path.write_text("\n".join(lines) + "\n")
    print(path.read_text())


if __name__ == "__main__":
    sys.exit(main())
