"""Octree and next-best-view benchmarks, one run on this machine, into benchmarks/results/octree.md:
1. the kernels (bench_octree): one default-kitchen scan pose into the octree, semap's parallel ray
   casting beside OctoMap's insertPointCloud; fringe voxels;
2. semap-octree on the whole default dataset (26 scan poses) at 5 and 10 cm, with semap's
   insertion and with OctoMap's insertPointCloud (method = octomap), same run, and the
   agreement of the two octrees' voxel states;
3. one planning step, semap-nbv end to end (runner's manifest).
Usage: /usr/bin/python3 benchmarks/run_octree.py [--build build] [--repetitions 3]"""
import argparse
import datetime
import json
import os
import statistics
import subprocess
import time
from pathlib import Path

from bench_common import ROOT, benchmark_rows, forced_step_timing, machine


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    bin_dir = Path(args.build) / "bin"
    subprocess.run(["build/bin/semap-run", "pipelines/quickstart.toml"], cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
    lines = ["# Octree benchmarks (semap-octree)", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_octree.py --repetitions {args.repetitions}`", "- medians of the repetitions", ""]
    rows = {b["run_name"].replace("/real_time", ""): b for b in benchmark_rows(bin_dir / "bench_octree", args.repetitions, env=dict(os.environ, SEMAP_RUN=str(ROOT / "runs/quickstart")))}
    ours, theirs = rows["semap_insert"]["real_time"], rows["octomap_insert"]["real_time"]
    lines += ["## 1. One scan pose (4 sweeps, about 121 000 points) at 5 cm", "",
              "| kernel | ms |", "|---|---|",
              f"| semap: rays cast in parallel (TBB, 2 threads) into a dense log-odds grid, the tree built once | {ours:.0f} |",
              f"| OctoMap insertPointCloud, sweep by sweep (Debian's, single-threaded) | {theirs:.0f} |",
              f"| OctoMap / semap | {theirs / ours:.1f} |",
              f"| fringe voxels of that octree | {rows['fringe']['real_time']:.0f} |", ""]
    lines += ["## 2. The default dataset (26 scan poses, 3.1 million points) end to end", "",
              "semap-octree reading the raw sweeps and the registered poses, inserting every scan, finding the fringe and writing",
              "the .ot file and the labels, 2 threads; the agreement: voxels known to either octree whose state (occupied, free,",
              "unknown) differs.", "",
              "| resolution | semap s | OctoMap insertPointCloud s | OctoMap / semap | voxels compared | differing | fringe voxels |", "|---|---|---|---|---|---|---|"]
    out = Path("/tmp/semap_octree_bench")
    out.mkdir(exist_ok=True)
    for resolution in (0.05, 0.10):
        seconds = {}
        for method in ("semap", "octomap"):
            times = []
            for _ in range(args.repetitions):
                start = time.perf_counter()
                subprocess.run([str(bin_dir / "semap-octree"), "--in", "dataset=runs/quickstart/kitchen-default", "--in", "poses=runs/quickstart/registration/poses.h5",
                                "--set", f"octree.resolution={resolution}", "--set", f"octree.method={method}", "--threads", "2",
                                "--out", f"octree={out}/{method}.ot", "--out", f"labels={out}/{method}.h5"], cwd=ROOT, check=True, capture_output=True)
                times.append(time.perf_counter() - start)
            seconds[method] = statistics.median(times)
        agreement = json.loads(subprocess.run([str(bin_dir / "bench_octree"), "--compare", f"{out}/semap.ot", f"{out}/octomap.ot"], capture_output=True,
                                              text=True, check=True).stdout)
        fringe = subprocess.run(["h5dump", "-H", "-d", "/fringe", f"{out}/semap.h5"], capture_output=True, text=True).stdout
        count = fringe.split("SIMPLE { (")[1].split(",")[0].strip() if "SIMPLE { (" in fringe else "?"
        lines.append(f"| {resolution * 100:.0f} cm | {seconds['semap']:.2f} | {seconds['octomap']:.2f} | {seconds['octomap'] / seconds['semap']:.1f} | "
                     f"{agreement['compared']} | {agreement['differing']} | {count} |")
        if resolution == 0.05:
            target = (seconds["semap"], agreement["differing"])
    lines += ["", f"Target: the default dataset at 5 cm under 3 s on 2 cores with the same occupancy as insertPointCloud: {target[0]:.2f} s, "
              f"{target[1]} voxels differing ({'met' if target[0] < 3 and target[1] == 0 else 'not met'})."]
    # 3. One planning step: semap-nbv end to end on the default dataset's 5 cm octree.
    seconds, memory = forced_step_timing(["build/bin/semap-run", "pipelines/quickstart.toml"], ROOT / "runs/quickstart", "nbv", 2, args.repetitions)
    lines += ["", "## 3. One planning step (semap-nbv)", "",
              "Reading the octree and its fringe, the costmaps (8 headings, 10 cm cells, the kernel over every fringe and occupied",
              "voxel), the navigation map, 100 views sampled and the laser model (68 beams x 16 lines, 8 m) cast from each, ranking,",
              f"writing both HDF5 files and both pictures: {seconds:.2f} s, {memory:.0f} MB peak, 2 threads (target 1 s: {'met' if seconds < 1 else 'not met'})."]
    (ROOT / "benchmarks/results/octree.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
