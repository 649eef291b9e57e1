"""Feature-SLAM benchmark (semap-slam), one run on this machine, into benchmarks/results/slam.md:
1. kernels on the default and IAS drives (bench_slam): semap's wall lines against PCL's
   SACSegmentation line model on the same scans, and the factor graph, ratios of medians;
2. the stage end to end from the runner's manifest at 1 and 2 threads;
3. the trajectory against the truth beside odometry alone (and registration's scan poses);
4. the surfaces placed with registration's, SLAM's and odometry's poses, against the truth;
5. odometry three times noisier (the default kitchen simulated again), SLAM with its default
   noise model and with the true one.
Usage: /usr/bin/python3 benchmarks/run_slam.py [--repetitions 5]"""
import argparse
import datetime
import json
import os
import subprocess
from pathlib import Path

from bench_common import ROOT, benchmark_rows, fetch_data, forced_step_timing, machine

IAS = "data/real-ias-kitchen-model/christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/kitchen_model/ias_kitchen_defs"
BIN = ROOT / "build/bin"
TMP = Path("/tmp/semap_slam_bench")
KITCHENS = (("default kitchen", ROOT / "runs/quickstart", "kitchen-default", ["pipelines/quickstart.toml"]),
            ("IAS kitchen", ROOT / "runs/ias_kitchen", "ias-kitchen", ["pipelines/ias_kitchen.toml", "--dataset", IAS]))


def run(*args):
    subprocess.run([str(a) for a in args], cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def slam_eval(poses, dataset, name):
    out = TMP / f"{name}_eval.json"
    run(BIN / "semap-evaluate", "--in", f"slam={poses}", "--in", f"dataset={dataset}", "--out", f"report={TMP}/r.md", "--out", f"metrics={out}")
    return json.loads(out.read_text())


def surfaces_eval(run_dir, dataset, poses, name):
    out = TMP / f"{name}_surfaces.h5"
    run(BIN / "semap-surfaces", "--in", f"clouds={run_dir}/preprocessed_scans", "--in", f"poses={poses}", "--out", f"surfaces={out}")
    metrics = TMP / f"{name}_surfaces.json"
    run(BIN / "semap-evaluate", "--in", f"surfaces={out}", "--in", f"poses={poses}", "--in", f"dataset={run_dir}/{dataset}", "--out", f"report={TMP}/r.md",
        "--out", f"metrics={metrics}")
    return json.loads(metrics.read_text())


def error_row(label, e):
    return f"| {label} | {e['rms_cm']:.2f} | {e['median_cm']:.2f} | {e['worst_cm']:.2f} | {e['final_cm']:.2f} | {e['median_deg']:.2f} | {e['worst_deg']:.2f} |"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repetitions", type=int, default=5)
    args = parser.parse_args()
    TMP.mkdir(exist_ok=True)
    fetch_data("real-ias-kitchen-model")
    for _, _, _, pipeline in KITCHENS:
        run(BIN / "semap-run", *pipeline)
    lines = ["# Feature-SLAM benchmarks (semap-slam)", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_slam.py --repetitions {args.repetitions}`", "- medians of the repetitions", ""]

    lines += ["## 1. Kernels (bench_slam, one thread)", "",
              "Wall lines of every base-laser scan of the drive: semap's RANSAC on nearby pairs with runs split at 15 cm gaps, against",
              "PCL's SACSegmentation (SACMODEL_LINE, the same 3 cm and 150 iterations, repeated while 25 inliers remain, no run",
              "splitting, so collinear walls are one line); the graph: association and every global solve over the whole drive.", "",
              "| drive | samples | semap lines ms | lines per scan | PCL lines ms | lines per scan | PCL / semap | graph ms | landmarks |",
              "|---|---|---|---|---|---|---|---|---|"]
    for title, run_dir, dataset, _ in KITCHENS:
        env = dict(os.environ, SEMAP_BENCH_PATH=str(run_dir / dataset / "path.h5"))
        rows = {b["run_name"].replace("/real_time", ""): b for b in benchmark_rows(BIN / "bench_slam", args.repetitions, env=env)}
        ours, pcl, graph = rows["semap_lines"], rows["pcl_lines"], rows["semap_graph"]
        lines.append(f"| {title} | {graph['samples']:.0f} | {ours['real_time']:.1f} | {ours['lines_per_scan']:.2f} | {pcl['real_time']:.1f} | "
                     f"{pcl['lines_per_scan']:.2f} | {pcl['real_time'] / ours['real_time']:.1f} | {graph['real_time']:.1f} | {graph['landmarks']:.0f} |")
    lines.append("")

    lines += ["## 2. The stage end to end (runner's manifest)", "",
              "semap-slam reading path.h5, lines, graph, writing the poses and the picture.", "", "| drive | threads | seconds | peak MB |", "|---|---|---|---|"]
    for title, run_dir, _, pipeline in KITCHENS:
        for threads in (1, 2):
            seconds, memory = forced_step_timing([str(BIN / "semap-run"), *pipeline], run_dir, "slam", threads, args.repetitions)
            lines.append(f"| {title} | {threads} | {seconds:.2f} | {memory:.0f} |")
    lines.append("")

    lines += ["## 3. The trajectory against the truth", "",
              "Position error in the map over every sample of the drive and at the scan poses (both trajectories start at the first",
              "scan pose's truth). Registration's figures are relative to its first scan (it anchors its map there).", ""]
    for title, run_dir, dataset, _ in KITCHENS:
        m = json.loads((run_dir / "slam/evaluation.json").read_text())
        reg = json.loads((run_dir / "registration/evaluation.json").read_text())[0]["registered_error"]
        lines += [f"### {title}: {m['samples']} samples over {m['driven_m']:.1f} m, {m['landmarks']} landmarks, {m['observations']} observations", "",
                  "| trajectory | RMS cm | median cm | worst cm | final cm | median deg | worst deg |", "|---|---|---|---|---|---|---|",
                  error_row("SLAM, every sample", m["slam"]), error_row("odometry, every sample", m["odometry"]),
                  error_row("SLAM, scan poses", m["slam_at_scans"]), error_row("odometry, scan poses", m["odometry_at_scans"]),
                  f"| registration, scan poses | | {reg['median_cm']:.2f} | {reg['worst_cm']:.2f} | | {reg['median_deg']:.2f} | {reg['worst_deg']:.2f} |", "",
                  f"SLAM's RMS is {m['odometry']['rms_cm'] / m['slam']['rms_cm']:.0f} times smaller than odometry's.", ""]

    lines += ["## 4. Surfaces placed with each trajectory", "",
              "semap-surfaces on the same preprocessed scans (default settings), each scan moved into the map with registration's,",
              "SLAM's or odometry's poses; against the model's truth surfaces.", "",
              "| kitchen | poses | found | in one piece | false | mean IoU of the found | worst height error cm |", "|---|---|---|---|---|---|---|"]
    for title, run_dir, dataset, _ in KITCHENS:
        odometry = TMP / f"{dataset}_odometry.h5"
        run(BIN / "semap-slam", "--set", "slam.mode=odometry", "--in", f"dataset={run_dir}/{dataset}", "--out", f"poses={odometry}")
        for label, poses in (("registration", run_dir / "registration/poses.h5"), ("SLAM", run_dir / "slam/poses.h5"), ("odometry alone", odometry)):
            e = surfaces_eval(run_dir, dataset, poses, f"{dataset}_{label.split()[0]}")
            heights = [abs(r["height_error_cm"]) for r in e["per_truth_surface"] if "height_error_cm" in r]
            ious = [r["iou"] for r in e["per_truth_surface"] if r["found"]]
            lines.append(f"| {title} | {label} | {e['found']} of {e['truth_surfaces']} | {e['one_piece']} | {e['false_surfaces']} | "
                         f"{sum(ious) / max(1, len(ious)):.3f} | {max(heights) if heights else 0:.2f} |")
    lines.append("")

    noisy = TMP / "noisy"
    run(BIN / "semap-run", "benchmarks/pipelines/slam_noisy_odometry.toml", "--out", noisy)
    dataset = noisy / "kitchen-default"
    default = slam_eval(noisy / "slam/poses.h5", dataset, "noisy_default")
    matched_poses = TMP / "noisy_matched.h5"
    run(BIN / "semap-slam", "--set", "slam.odometry_trans_sigma=0.06", "--set", "slam.odometry_rot_sigma=0.06", 
        "--in", f"dataset={dataset}", "--out", f"poses={matched_poses}")
    matched = slam_eval(matched_poses, dataset, "noisy_matched")
    lines += ["## 5. Odometry three times noisier", "",
              "The default kitchen simulated again with 6 % translation and 6 % rotation noise (the drift per metre as before)",
              "(benchmarks/pipelines/slam_noisy_odometry.toml); SLAM with its default noise model (2 %) and with the true one.", "",
              "| trajectory | RMS cm | median cm | worst cm | final cm | median deg | worst deg |", "|---|---|---|---|---|---|---|",
              error_row("odometry", default["odometry"]), error_row("SLAM, default model", default["slam"]), error_row("SLAM, true model", matched["slam"]), ""]
    (ROOT / "benchmarks/results/slam.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
