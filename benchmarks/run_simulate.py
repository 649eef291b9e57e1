"""Simulator benchmark: kernels (semap's Embree ray caster against Open3D's RaycastingScene on
the same sweep of rays, the whole laser sweep, one camera image) and the end-to-end default
dataset (26 poses of about 120 000 points, images, episodes, the drive) timed by semap-run's
manifest, at 1 and 2 threads. Writes benchmarks/results/simulate.md.
Usage: /usr/bin/python3 benchmarks/run_simulate.py [--build build] [--repetitions 3]"""
import argparse
import datetime
import json
import sys
import tempfile
from pathlib import Path

from bench_common import ROOT, forced_step_timing, kernel_medians, machine


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    build = Path(args.build)
    k = kernel_medians(build / "bin" / "bench_simulate", max(args.repetitions, 5))
    e2e = {}
    with tempfile.TemporaryDirectory() as tmp:
        pipeline = Path(tmp) / "simulate.toml"
        pipeline.write_text("[[steps]]\nname = \"simulate\"\nstage = \"simulate\"\nseed = 1\n"
                            f"config = \"{ROOT / 'configs/datasets/kitchen-default.toml'}\"\nout = {{ dataset = \"kitchen-default\" }}\n")
        runner = [str(build / "bin" / "semap-run"), str(pipeline), "--out", tmp]
        for threads in (1, 2):
            e2e[threads] = forced_step_timing(runner, tmp, "simulate", threads, args.repetitions)
        truth = json.loads((Path(tmp) / "kitchen-default" / "truth.json").read_text())
        contents = (f"{len(truth['scan_poses'])} scan poses, {len(truth['interactions'])} interaction episodes")
    lines = ["# Simulator benchmark", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_simulate.py --repetitions {args.repetitions}`",
             "- scene: the default generated kitchen (seed 0 for kernels, seed 1 end to end); figures are medians", "",
             "## Kernels (Google Benchmark, one binary)", "",
             "| kernel | threads | semap ms | Open3D ms | ratio Open3D/semap |", "|---|---|---|---|---|"]
    for t in (1, 2):
        s, o = k[f"semap_raycast/{t}"], k.get(f"open3d_raycast/{t}")
        lines.append(f"| cast one sweep (30 268 rays), packets of 16 | {t} | {s:.2f} | " + (f"{o:.2f} | {o / s:.2f} |" if o else "n/a | n/a |"))
        single = k[f"semap_raycast_single/{t}"]
        lines.append(f"| the same, one ray at a time | {t} | {single:.2f} | " + (f"{o:.2f} | {o / single:.2f} |" if o else "n/a | n/a |"))
    for name, label in (("semap_laser_sweep", "tilting-laser sweep with noise and frames"), ("semap_camera_image", "640x480 camera image")):
        for t in (1, 2):
            lines.append(f"| {label} | {t} | {k[f'{name}/{t}']:.2f} | no peer | |")
    lines += ["", "Open3D's RaycastingScene wraps the same Embree library; semap's sensors cast",
              "packets of 16 coherent rays (rtcIntersect16) inside a TBB loop. Neither peer simulates a PR2's sensors, so the",
              "sweep and image rows have none.", "",
              "## End to end: `semap-simulate` on the default kitchen (semap-run manifest)", "",
              "| threads | seconds | peak memory MB |", "|---|---|---|"]
    for t in (1, 2):
        lines.append(f"| {t} | {e2e[t][0]:.1f} | {e2e[t][1]:.0f} |")
    lines += ["", "Issue 3 asks for \"well under a minute on 2 cores\" for the default dataset (about 120 000 points per pose):",
              f"measured {e2e[2][0]:.1f} s at 2 threads for {contents}, their camera images and the drive."]
    out = ROOT / "benchmarks/results/simulate.md"
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())


if __name__ == "__main__":
    sys.exit(main())
