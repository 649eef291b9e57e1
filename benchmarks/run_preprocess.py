"""Preprocessing benchmark: kernels (Google Benchmark, semap vs PCL vs Open3D in one binary)
and the end-to-end job (semap-run's manifest vs PCL's command-line tools vs Open3D's Python
API) on the same 120 000-point cloud, at 1 and 2 threads. Writes benchmarks/results/preprocess.md.
Usage: /usr/bin/python3 benchmarks/run_preprocess.py [--build build] [--repetitions 5]"""
import argparse
import datetime
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_common import ROOT, forced_step_timing, kernel_medians, machine
MEAN_K, STDDEV_MUL, NORMAL_K = 20, 1.0, 20  # configs/quickstart.toml


def timed(cmd, env=None):
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    return time.perf_counter() - start


def end_to_end(build, repetitions, work):
    run_dir = work / "run"
    runner = [str(build / "bin" / "semap-run"), str(ROOT / "benchmarks/pipelines/preprocess.toml"), "--out", str(run_dir)]
    subprocess.run(runner, check=True, stderr=subprocess.DEVNULL)
    cloud = run_dir / "scan/cloud.pcd"
    times = {}
    for threads in (1, 2):
        times[f"semap/{threads}"] = forced_step_timing(runner, run_dir, "preprocess", threads, repetitions)[0]
    # PCL's own tools: StatisticalOutlierRemoval then NormalEstimation (single-threaded).
    samples = []
    for _ in range(repetitions):
        samples.append(timed(["pcl_outlier_removal", str(cloud), str(work / "pcl_sor.pcd"), "-method", "statistical",
                              "-mean_k", str(MEAN_K), "-std_dev_mul", str(STDDEV_MUL)]) +
                       timed(["pcl_normal_estimation", str(work / "pcl_sor.pcd"), str(work / "pcl_out.pcd"), "-k", str(NORMAL_K)]))
    times["pcl_tools/1"] = statistics.median(samples)
    viewpoint = "3.0 2.2 1.4".split()  # the generator's sensor origin
    for threads in (1, 2):
        env = dict(os.environ, OMP_NUM_THREADS=str(threads))
        cmd = ["/usr/bin/python3", str(ROOT / "benchmarks/peers/open3d_preprocess.py"), str(cloud), str(work / "o3d.pcd"),
               str(MEAN_K), str(STDDEV_MUL), str(NORMAL_K)] + viewpoint
        times[f"open3d_python/{threads}"] = statistics.median(timed(cmd, env) for _ in range(repetitions))
    return times


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--repetitions", type=int, default=5)
    args = parser.parse_args()
    build = Path(args.build)
    with tempfile.TemporaryDirectory() as tmp:
        k = kernel_medians(build / "bin" / "bench_preprocess", args.repetitions)
        e = end_to_end(build, args.repetitions, Path(tmp))
    lines = ["# Preprocessing benchmark", "",
             f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_preprocess.py --repetitions {args.repetitions}`",
             f"- cloud: synthetic room corner (semap-generate-cloud, seed 1), 122 400 points; k = {MEAN_K}, "
             f"stddev x {STDDEV_MUL}, normals from {NORMAL_K} nearest neighbours",
             "- figures are medians of the repetitions; ratio = peer time / semap time (above 1: semap is faster)", "",
             "## Kernels (Google Benchmark, one binary)", "", "| kernel | threads | semap ms | PCL ms | ratio PCL/semap | Open3D ms | ratio Open3D/semap |",
             "|---|---|---|---|---|---|---|"]
    for kernel in ("outliers", "normals"):
        for t in (1, 2):
            s, p, o = k.get(f"semap_{kernel}/{t}"), k.get(f"pcl_{kernel}/{t}"), k.get(f"open3d_{kernel}/{t}")
            lines.append(f"| {kernel} | {t} | {s:.1f} | {p:.1f} | {p / s:.2f} | " +
                         (f"{o:.1f} | {o / s:.2f} |" if o else "n/a | n/a |"))
    lines += ["", "PCL's StatisticalOutlierRemoval is single-threaded (the 2-thread row runs it the same way); "
              "its normals are NormalEstimationOMP.", "",
              "## End to end (reading the PCD, the job, writing the PCD)", "",
              "| job | threads | seconds | ratio peer/semap |", "|---|---|---|---|"]
    for t in (1, 2):
        lines.append(f"| semap-preprocess (semap-run manifest) | {t} | {e[f'semap/{t}']:.3f} | 1.00 |")
    lines.append(f"| pcl_outlier_removal + pcl_normal_estimation | 1 | {e['pcl_tools/1']:.3f} | {e['pcl_tools/1'] / e['semap/1']:.2f} |")
    for t in (1, 2):
        lines.append(f"| Open3D Python (read, SOR, normals, write) | {t} | {e[f'open3d_python/{t}']:.3f} | "
                     f"{e[f'open3d_python/{t}'] / e[f'semap/{t}']:.2f} |")
    lines += ["", "The Open3D rows include starting Python and importing Open3D (0.5 s of `import open3d, numpy` on this machine); "
              "the kernel table is the like-for-like comparison."]
    out = ROOT / "benchmarks/results/preprocess.md"
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())


if __name__ == "__main__":
    sys.exit(main())
