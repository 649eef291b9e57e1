"""Interpretation benchmarks (planes, fixtures, fronts), all in one run on this machine, into
benchmarks/results/interpretation.md:
1. kernels on the default registered map (runs/quickstart) and PCL's colour scene, semap beside
   PCL's and Open3D's own functions for the same job (bench_interpretation), ratios of medians;
2. the three stages end to end on the default map (wall seconds from the runner's manifest),
   against the target of 5 s together on 2 cores;
3. accuracy against the truth: the default kitchen at 0.5, 1 and 2 cm range noise, a second
   generated kitchen, and the paper's IAS kitchen (pipelines/interpretation_sweep.toml,
   pipelines/ias_kitchen.toml), with the issue's targets;
4. real data: PCL's plane test cloud and PCL's colour region-growing scene.
Usage: /usr/bin/python3 benchmarks/run_interpretation.py [--build build] [--repetitions 3]"""
import argparse
import datetime
import json
import os
import re
import statistics
import subprocess
from pathlib import Path

from bench_common import ROOT, fetch_data, benchmark_rows, forced_step_timing, machine

IAS_MODEL = "data/real-ias-kitchen-model/christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/kitchen_model/ias_kitchen_defs"
COLOUR_SCENE = "data/real-colour-scene/PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/tutorials/region_growing_rgb_tutorial.pcd"
PLANE_TEST = "data/real-pcl-test-clouds/PointCloudLibrary/pcl/1fdb03883eab28f642e938d9bf4d317903212cb4/test/sac_plane_test.pcd"


def run(argv, **kw):
    return subprocess.run(argv, cwd=ROOT, check=True, **kw)


def kernels(bin_dir, repetitions):
    env = dict(os.environ, SEMAP_BENCH_MAP=str(ROOT / "runs/quickstart/registration/map.pcd"), SEMAP_BENCH_COLOUR_SCENE=str(ROOT / COLOUR_SCENE))
    rows = {b["run_name"].replace("/real_time", "").replace("/iterations:1", ""): b for b in benchmark_rows(bin_dir / "bench_interpretation", repetitions, env=env)}
    jobs = [
        ("normals in the map (8 cm radius PCA)", "semap_normals", None, None, "points"),
        ("planes along the main axes, parts, labels (normals given)", "semap_planes", "pcl_planes", "open3d_planes", "planes"),
        ("fixtures: prisms, clusters, lines (planes given)", "semap_fixtures", "pcl_fixtures", None, None),
        ("fronts: colour region growing from each fixture", "semap_fronts", None, None, "hypotheses"),
        ("colour regions of PCL's colour scene (307 200 points)", "semap_colour_regions", "pcl_region_growing_rgb", None, "regions"),
    ]
    lines = ["| job | semap 1 thread ms | semap 2 threads ms | PCL ms | Open3D ms | PCL / semap (2 threads) | found: semap / PCL / Open3D |",
             "|---|---|---|---|---|---|---|"]
    for title, ours, pcl, o3d, counter in jobs:
        one, two = rows.get(f"{ours}/1"), rows.get(f"{ours}/2")
        peer, other = rows.get(pcl) if pcl else None, rows.get(o3d) if o3d else None
        if ours == "semap_fixtures":
            found = f"{two['handles']:.0f} handles + {two['knobs']:.0f} knobs / {peer['lines']:.0f} lines / -"
        elif counter:
            found = " / ".join([f"{two[counter]:.0f}"] + [f"{r[counter]:.0f}" if r else "-" for r in (peer, other)])
        else:
            found = "-"
        lines.append(f"| {title} | {one['real_time']:.0f} | {two['real_time']:.0f} | {peer['real_time']:.0f} | " if peer else
                     f"| {title} | {one['real_time']:.0f} | {two['real_time']:.0f} | - | ")
        lines[-1] += (f"{other['real_time']:.0f} | " if other else "- | ") + (f"{peer['real_time'] / two['real_time']:.1f} | " if peer else "- | ") + found + " |"
    return lines


def stage_timings(repetitions):
    runner = ["build/bin/semap-run", "pipelines/quickstart.toml"]
    run(runner, stderr=subprocess.DEVNULL)
    out, total = [], {1: 0.0, 2: 0.0}
    for step in ("planes", "fixtures", "fronts"):
        cells = []
        for threads in (1, 2):
            seconds, memory = forced_step_timing(runner, ROOT / "runs/quickstart", step, threads, repetitions)
            total[threads] += seconds
            cells.append(f"{seconds:.2f} s ({memory:.0f} MB)")
        out.append(f"| semap-{step} | " + " | ".join(cells) + " |")
    run(runner + ["--force", "planes"], stderr=subprocess.DEVNULL)  # leave the default thread count's outputs
    out.append(f"| all three | {total[1]:.2f} s | {total[2]:.2f} s |")
    return out, total


def accuracy_rows(label, metrics):
    m = json.loads(Path(metrics).read_text())
    h, k, f = m["handles"], m["knobs"], m["fronts"]
    s = m["planes"]["summary"]
    right = sum(v["labelled_right"] for t, v in s.items() if t != "shelf")
    truth = sum(v["truth"] for t, v in s.items() if t != "shelf")
    normal = max(v["normal_error_deg_worst"] for v in s.values())
    return (f"| {label} | {right} / {truth} | {normal:.2f} | {h['matched']} / {h['truth']} ({h['found'] - h['matched']} false) | "
            f"{h['centre_error_cm']['median']:.2f} / {h['centre_error_cm']['worst']:.2f} | {k['matched']} / {k['truth']} ({k['found'] - k['matched']} false) | "
            f"{f['within_target']} / {f['truth']} | {f['iou_median']:.2f} | {f['ambiguous']} / {f['hypotheses']} |")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    bin_dir = Path(args.build) / "bin"
    fetch_data("real-colour-scene", "real-pcl-test-clouds", "real-ias-kitchen-model")
    lines = ["# Interpretation benchmarks (planes, fixtures, fronts)", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_interpretation.py --repetitions {args.repetitions}`", "- medians of the repetitions", ""]
    run(["build/bin/semap-run", "pipelines/quickstart.toml"], stderr=subprocess.DEVNULL)
    lines += ["## 1. Kernels", "",
              "On the default registered map (`runs/quickstart/registration/map.pcd`: 26 scans, 266 358 points at 3 cm), file reading not",
              "timed. Peers do the same job with their own functions: PCL's SACSegmentation (SACMODEL_PERPENDICULAR_PLANE along semap's three",
              "axes, 2.5 cm, 0.025 rad, 1000 iterations, repeated while 500 inliers remain) with EuclideanClusterExtraction (10 cm, 500 points);",
              "Open3D's segment_plane (unconstrained: it has no axis model) repeated the same way with cluster_dbscan (10 cm) for the parts;",
              "PCL's ExtractPolygonalPrismData, EuclideanClusterExtraction (5 cm, 5 points) and SACMODEL_LINE over semap's front hulls; PCL's",
              "RegionGrowingRGB with its tutorial's parameters on the tutorial's cloud. PCL and Open3D run single-threaded here.", ""]
    lines += kernels(bin_dir, args.repetitions)
    timing, total = stage_timings(args.repetitions)
    lines += ["", "## 2. The stages end to end", "",
              "The default map through the three stages as `semap-run pipelines/quickstart.toml` runs them (reading the map and writing",
              "the artifacts included); wall seconds and peak memory from the manifest.", "",
              "| stage | 1 thread | 2 threads |", "|---|---|---|"] + timing
    lines += ["", f"Target: the three together under 5 s on 2 cores: measured {total[2]:.2f} s ({'met' if total[2] < 5 else 'not met'})."]

    run(["build/bin/semap-run", "pipelines/interpretation_sweep.toml"], stderr=subprocess.DEVNULL)
    run(["build/bin/semap-run", "pipelines/ias_kitchen.toml", "--dataset", IAS_MODEL], stderr=subprocess.DEVNULL)
    lines += ["", "## 3. Against the truth", "",
              "Each dataset simulated, coloured, preprocessed, registered with the defaults, then interpreted with the defaults.",
              "Planes: floor, ceiling, walls, counter tops and tables labelled right, of those in the truth (shelves below); normal error",
              "the worst over them. Handles and knobs: matched / in the truth; centre error in the front plane, median / worst.",
              "Fronts: truth doors and drawers whose best hypothesis has IoU >= 0.9 and width and height within 2 cm.", "",
              "| dataset | planes labelled right | normal error deg (worst) | handles | handle centre cm | knobs | fronts within target | median best IoU | ambiguous hypotheses |",
              "|---|---|---|---|---|---|---|---|---|"]
    sweep = ROOT / "runs/interpretation_sweep"
    for variant, label in (("noise-0.5cm", "default kitchen, 0.5 cm range noise"), ("noise-1cm", "default kitchen, 1 cm (default)"),
                           ("noise-2cm", "default kitchen, 2 cm"), ("seed-2", "kitchen of seed 2, 1 cm")):
        lines.append(accuracy_rows(label, sweep / variant / "interpretation/evaluation.json"))
    ias = ROOT / "runs/ias_kitchen/interpretation/evaluation.json"
    lines.append(accuracy_rows("IAS kitchen (the paper's), 1 cm", ias))
    m = json.loads(ias.read_text())
    h = m["handles"]
    handles_met = h["matched"] == h["truth"] and h["found"] == h["matched"] and h["centre_error_cm"]["worst"] < 1.0
    fronts_met = m["fronts"]["within_target"] == m["fronts"]["truth"]
    lines += ["", "Targets of the issue on the IAS kitchen at default noise:", "",
              f"- all 22 handles found, no false handle, centre error under 1 cm: {h['matched']} of {h['truth']} found, "
              f"{h['found'] - h['matched']} false, centre error {h['centre_error_cm']['median']:.2f} cm median, {h['centre_error_cm']['worst']:.2f} cm worst "
              f"({'met' if handles_met else 'not met'})",
              f"- every front's rectangle with IoU >= 0.9 and extents within 2 cm: {m['fronts']['within_target']} of {m['fronts']['truth']} "
              f"({'met' if fronts_met else 'not met'})",
              "", "Per front (IAS kitchen), from `runs/ias_kitchen/interpretation/evaluation.md`:", ""]
    report = (ROOT / "runs/ias_kitchen/interpretation/evaluation.md").read_text()
    lines += report[report.index("| front |"):].strip().splitlines()

    out = subprocess.run([str(bin_dir / "semap-planes"), "--in", f"cloud={PLANE_TEST}", "--out", "planes=/tmp/semap_sac_plane.h5"], cwd=ROOT,
                         capture_output=True, text=True, check=True)
    dump = subprocess.run(["h5dump", "-d", "/coefficients", "/tmp/semap_sac_plane.h5"], capture_output=True, text=True, check=True).stdout
    a, b, c, d = [float(x) for x in re.search(r"\(0,0\): ([^\n]+)", dump).group(1).rstrip(",").split(",")[:4]]
    regions = subprocess.run([str(bin_dir / "semap-fronts"), "--in", f"cloud={COLOUR_SCENE}", "--set", "grow_radius=0.01", "--set", "seed_radius=0.005",
                              "--out", "regions=/tmp/semap_regions.pcd"], cwd=ROOT, capture_output=True, text=True, check=True).stderr
    summary = re.search(r"(\d+ colour regions.*)", regions).group(1)
    lines += ["", "## 4. Real data", "",
              f"- PCL's `sac_plane_test.pcd` (3283 points, no normals: estimated): the largest plane a/d, b/d, c/d = {a / d:.4f}, {b / d:.4f}, {c / d:.4f};",
              "  PCL's own test expects -0.8964, -0.5868, -1.208 within 0.1.",
              f"- PCL's colour region-growing scene (`semap-fronts --in cloud=... --out regions=...`, 1 cm growing radius): {summary}.",
              "  PCL's RegionGrowingRGB with its tutorial's parameters finds the count in the kernel table above."]
    (ROOT / "benchmarks/results/interpretation.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
