"""Horizontal-surface benchmark (semap-surfaces), one run on this machine, into
benchmarks/results/surfaces.md:
1. the default kitchen (26 scans) end to end from the runner's manifest at 1 and 2 threads,
   beside the same job through Open3D (iterative segment_plane, DBSCAN at 10 cm), same scans;
2. against the simulator's truth (default and IAS kitchens): found, in one piece, height error;
   and what Trevor et al.'s 500-point and 10 cm rules lose beside other settings;
3. the labelled mOSD learn scenes, the tuning part beside the test part (datasets/splits.toml):
   the table's IoU beside the plain baseline (Open3D's largest RANSAC plane, 1 cm, 1000
   iterations), each scene's time beside the baseline's;
4. pipelines/real_cloud.toml on every learn scene: the table plane labelled, the surface's height
   and the object points in it.
Usage: /usr/bin/python3 benchmarks/run_surfaces.py [--repetitions 3] [--mosd-only: sections 3 and 4 only]"""
import argparse
import datetime
import json
import shutil
import statistics
import subprocess
import time
import tomllib
from pathlib import Path

import numpy as np
import open3d as o3d

from bench_common import ROOT, fetch_data, forced_step_timing, machine
from eval_registration import dataset_values

IAS = "data/real-ias-kitchen-model/christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/kitchen_model/ias_kitchen_defs"
MOSD = ROOT / "data/real-mosd/PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/segmentation/mOSD/learn"
BIN = ROOT / "build/bin"
TMP = Path("/tmp/semap_surfaces_bench")


def run(*args):
    subprocess.run([str(a) for a in args], cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def evaluate(surfaces, run_dir, dataset):
    out = TMP / (Path(surfaces).stem + "_eval.json")
    run(BIN / "semap-evaluate", "--in", f"surfaces={surfaces}", "--in", f"poses={run_dir}/registration/poses.h5", "--in", f"dataset={run_dir}/{dataset}",
        "--out", f"report={TMP}/r.md", "--out", f"metrics={out}")
    return json.loads(out.read_text())


def open3d_job(run_dir):
    """The same job with Open3D's own functions: per scan, the largest plane (segment_plane, 2 cm,
    1000 iterations) until fewer than 500 inliers; level ones clustered by DBSCAN (10 cm)."""
    poses = dataset_values(f"{run_dir}/registration/poses.h5", "/map_from_scan").reshape(-1, 4, 4)
    clouds = sorted(Path(run_dir, "preprocessed_scans").glob("scan_*.pcd"))
    loaded = [o3d.io.read_point_cloud(str(c)) for c in clouds]
    start = time.perf_counter()
    surfaces = 0
    for cloud, pose in zip(loaded, poses):
        rest = o3d.geometry.PointCloud(cloud).transform(pose)
        while len(rest.points) >= 500:
            plane, inliers = rest.segment_plane(0.02, 3, 1000)
            if len(inliers) < 500:
                break
            if abs(plane[2]) >= np.cos(np.radians(10)):
                labels = np.array(rest.select_by_index(inliers).cluster_dbscan(0.1, 1))
                surfaces += int(sum(np.sum(labels == k) >= 500 for k in range(labels.max() + 1)))
            rest = rest.select_by_index(inliers, invert=True)
    return time.perf_counter() - start, surfaces


def mosd_baseline(scene):
    t = o3d.t.io.read_point_cloud(str(MOSD / f"{scene}.pcd"))
    p, lab = t.point.positions.numpy(), t.point.label.numpy()[:, 0]
    finite = np.isfinite(p).all(1)
    valid, table = finite & (lab != 0), finite & (lab != 0) & (lab >= 1) & (lab <= 9)
    idx = np.where(finite)[0]
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p[idx].astype(np.float64)))
    o3d.utility.random.seed(0)
    _, inliers = cloud.segment_plane(0.01, 3, 1000)
    detected = np.zeros(len(p), bool)
    detected[idx[inliers]] = True
    detected &= valid
    return (detected & table).sum() / (detected | table).sum()


def ours_mosd(scene, sets=()):
    out = TMP / f"{scene}.h5"
    start = time.perf_counter()
    run(BIN / "semap-surfaces", "--config", "configs/mosd.toml", *sum((["--set", s] for s in sets), []), "--in", f"cloud={MOSD / scene}.pcd", "--out", f"surfaces={out}")
    seconds = time.perf_counter() - start
    run(BIN / "semap-evaluate", "--in", f"surfaces={out}", "--in", f"labelled={MOSD / scene}.pcd", "--out", f"report={TMP}/r.md", "--out", f"metrics={TMP}/m.json")
    return json.loads((TMP / "m.json").read_text()), seconds


def mosd_section():
    """The table against its labels on every learn scene, the tuning part (datasets/splits.toml) beside the test part."""
    split = tomllib.loads((ROOT / "datasets/splits.toml").read_text())["mosd"]
    lines = ["## 3. mOSD: the table against its labels", "",
             "Kinect clouds in the camera frame; semap-surfaces with configs/mosd.toml (up estimated from the largest plane, 1 cm,",
             "normals from the organized cloud's pixels); the baseline is Open3D's largest RANSAC plane (1 cm, 1000 iterations),",
             "the same IoU over the valid points. semap is scored on the surface the table's labels overlap most; a table in",
             "pieces is counted as split. configs/mosd.toml was chosen on the tuning part only (datasets/splits.toml).", "",
             f"Run {datetime.date.today().isoformat()} on {machine()} (`/usr/bin/python3 benchmarks/run_surfaces.py`, or with `--mosd-only`).", ""]
    parts = {}
    for part in ("tuning", "test"):
        rows = []
        for scene in split[part]:
            start = time.perf_counter()
            b = mosd_baseline(scene)
            base_seconds = time.perf_counter() - start
            m, seconds = ours_mosd(scene)
            rows.append((scene, b, m["iou"], seconds, base_seconds, m["table_pieces"]))
        parts[part] = rows
        lines += [f"### {part} part ({len(rows)} scenes)", "", "| scene | Open3D plane IoU | semap IoU | table pieces | semap s | Open3D s |",
                  "|---|---|---|---|---|---|"]
        lines += [f"| {r[0]} | {r[1]:.4f} | {r[2]:.4f} | {r[5]} | {r[3]:.2f} | {r[4]:.2f} |" for r in rows]
        lines += [f"| mean | {statistics.mean(r[1] for r in rows):.4f} | {statistics.mean(r[2] for r in rows):.4f} | | "
                  f"{statistics.median(r[3] for r in rows):.2f} (median) | {statistics.median(r[4] for r in rows):.2f} (median) |", ""]
    for part, rows in parts.items():
        mean, lowest = statistics.mean(r[2] for r in rows), min(r[2] for r in rows)
        below = [r[0] for r in rows if r[2] < r[1] - 0.005]
        split_tables = [r[0] for r in rows if r[5] > 1]
        lines.append(f"- {part} part: mean IoU {mean:.4f} (target at least 0.99: {'met' if mean >= 0.99 else 'not met'}), lowest {lowest:.4f}; "
                     f"scenes more than 0.005 below the baseline: {len(below)} {below if below else ''}; split tables: {len(split_tables)}.")
    lines.append("")
    return lines


def real_cloud_section():
    """pipelines/real_cloud.toml on every learn scene: the planes' labels, and the largest surface's height against the
    labelled table points' median height and its points whose nearest cloud point is labelled an object."""
    split = tomllib.loads((ROOT / "datasets/splits.toml").read_text())["mosd"]
    part_of = {scene: part for part in ("tuning", "test") for scene in split[part]}
    lines = ["## 4. One real cloud through pipelines/real_cloud.toml (every mOSD learn scene)", "",
             "import, colorize, preprocess, register (one scan: the map is the scan at 1 cm), planes and surfaces with the up",
             "direction estimated. Per scene: the planes' labels; the largest surface's height against the median height of the",
             "points labelled table (along the surface's normal); its points (1 cm thinned) whose nearest cloud point is labelled",
             "an object, and of those the ones above the table's band (higher over the labelled table's median height than 99 %",
             "of the table's own points: an object's body; the others are where the objects stand, at the table's height, where",
             "the labels' edges meet); the whole job's time.", "",
             "| scene | part | plane labels | surfaces | height error cm | object points | above the band | job s |",
             "|---|---|---|---|---|---|---|---|"]
    names = ["floor", "ceiling", "wall", "counter_top", "table", "shelf", "underside", "front"]
    summary = {"tuning": [], "test": []}
    for scene in split["tuning"] + split["test"]:
        out = TMP / "real_cloud" / scene
        shutil.rmtree(out, ignore_errors=True)  # the runner would reuse a previous run's outputs
        start = time.perf_counter()
        run(BIN / "semap-run", "pipelines/real_cloud.toml", "--dataset", MOSD / f"{scene}.pcd", "--out", out)
        seconds = time.perf_counter() - start
        labels = [names[int(v)] for v in dataset_values(out / "planes.h5", "/label")]
        counts, normals = dataset_values(out / "surfaces.h5", "/points"), dataset_values(out / "surfaces.h5", "/normal").reshape(-1, 3)
        k = int(np.argmax(counts))
        surface = np.asarray(o3d.io.read_point_cloud(str(out / f"surface_clouds/surface_{k:03d}.pcd")).points)
        t = o3d.t.io.read_point_cloud(str(MOSD / f"{scene}.pcd"))
        p, lab = t.point.positions.numpy(), t.point.label.numpy()[:, 0]
        finite = np.isfinite(p).all(1)
        table = finite & (lab >= 1) & (lab <= 9)
        error = np.median(surface @ normals[k]) - np.median(p[table] @ normals[k])
        labelled = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p[finite].astype(np.float64)))
        tree = o3d.geometry.KDTreeFlann(labelled)  # holds no reference: the cloud must outlive it
        finite_labels = lab[finite]
        # An object point of the surface is above the table's band when it lies higher over the labelled table's median
        # than the table's own points do (their 99th percentile): an object's body, not where it stands on the table.
        table_heights = p[table] @ normals[k] - np.median(p[table] @ normals[k])
        band = np.percentile(np.abs(table_heights), 99)
        on_object = [q for q in surface if finite_labels[tree.search_knn_vector_3d(q.astype(np.float64), 1)[1][0]] >= 10]
        objects = len(on_object)
        above = sum(int(q @ normals[k] - np.median(p[table] @ normals[k]) > band) for q in on_object)
        summary[part_of[scene]].append((scene, "table" in labels or "counter_top" in labels, abs(error), objects / len(surface), above))
        lines.append(f"| {scene} | {part_of[scene]} | {', '.join(labels)} | {len(counts)} | {100 * error:.2f} | {objects} of {len(surface)} | "
                     f"{above} | {seconds:.2f} |")
    lines.append("")
    for part, rows in summary.items():
        labelled = sum(r[1] for r in rows)
        within = sum(r[2] < 0.01 for r in rows)
        worst = max(rows, key=lambda r: r[3])
        lines.append(f"- {part} part: a plane labelled table or counter top on {labelled} of {len(rows)}; the table's height within 1 cm on "
                     f"{within} of {len(rows)} (worst {100 * max(r[2] for r in rows):.2f} cm); object points in it at most "
                     f"{100 * worst[3]:.1f} % ({worst[0]}), none on {sum(r[3] == 0 for r in rows)}; above the table's band "
                     f"{sum(r[4] for r in rows)} in all (none on {sum(r[4] == 0 for r in rows)} of {len(rows)}).")
    lines.append("")
    return lines


def truth_table(m):
    rows = ["| truth surface | height m | area m2 | top-face points (best scan) | observable | covered | one piece | IoU | height error cm | scans |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for r in m["per_truth_surface"]:
        rows.append(f"| {r['object']} | {r['height']:.3f} | {r['area_m2']:.2f} | {r['top_points']} ({r['top_points_best_scan']}) | "
                    f"{'yes' if r['observable'] else 'no'} | {r['covered_share']:.2f} | {'yes' if r['one_piece'] else 'no'} | "
                    + (f"{r['iou']:.2f} | {r['height_error_cm']:.2f} | {r['scans']} |" if "iou" in r else "- | - | - |"))
    return rows


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--mosd-only", action="store_true", help="rerun sections 3 and 4 only, keeping the file's sections 1 and 2")
    args = parser.parse_args()
    TMP.mkdir(exist_ok=True)
    if args.mosd_only:
        fetch_data("real-mosd")
        target = ROOT / "benchmarks/results/surfaces.md"
        kept = target.read_text().split("## 3. mOSD")[0]
        target.write_text(kept + "\n".join(mosd_section() + real_cloud_section()) + "\n")
        print(target.read_text())
        return
    fetch_data("real-mosd", "real-ias-kitchen-model")
    run(BIN / "semap-run", "pipelines/quickstart.toml")
    run(BIN / "semap-run", "pipelines/ias_kitchen.toml", "--dataset", IAS, "--until", "evaluate_surfaces")
    lines = ["# Horizontal-surface benchmarks (semap-surfaces)", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_surfaces.py --repetitions {args.repetitions}`", "- medians of the repetitions", ""]
    runner = [str(BIN / "semap-run"), "pipelines/quickstart.toml"]
    timing = {t: forced_step_timing(runner, ROOT / "runs/quickstart", "surfaces", t, args.repetitions) for t in (1, 2)}
    peer = [open3d_job(ROOT / "runs/quickstart") for _ in range(args.repetitions)]
    peer_seconds = statistics.median(p[0] for p in peer)
    lines += ["## 1. The default kitchen's 26 scans (about 3.1 million points) end to end", "",
              "semap-surfaces reading the preprocessed scans and the poses, finding, merging and writing the surfaces, their clouds",
              "and the picture (runner's manifest); Open3D: the same per-scan loop with its own segment_plane and DBSCAN on the",
              "same scans, clouds in memory, no merging (so it does less).", "",
              "| run | threads | seconds | peak MB |", "|---|---|---|---|",
              f"| semap-surfaces | 1 | {timing[1][0]:.2f} | {timing[1][1]:.0f} |", f"| semap-surfaces | 2 | {timing[2][0]:.2f} | {timing[2][1]:.0f} |",
              f"| Open3D segment_plane + cluster_dbscan ({peer[0][1]} surfaces before merging) | 2 | {peer_seconds:.2f} | |",
              f"| Open3D / semap (2 threads) | | {peer_seconds / timing[2][0]:.1f} | |", "",
              f"Target: the whole stage under 5 s on 2 cores: {'met' if timing[2][0] < 5 else 'not met'} ({timing[2][0]:.2f} s).", ""]
    lines += ["## 2. Against the simulator's truth", ""]
    for title, run_dir, dataset in (("default kitchen", ROOT / "runs/quickstart", "kitchen-default"), ("IAS kitchen", ROOT / "runs/ias_kitchen", "ias-kitchen")):
        m = json.loads((run_dir / "surfaces/evaluation.json").read_text())
        lines += [f"### {title}: {m['found']} of {m['truth_surfaces']} found, {m['one_piece']} in one piece, {m['surfaces']} surfaces, {m['false_surfaces']} false", "",
                  f"Observable (0.05 m2 or more, 0.3 to 2.2 m high, 500 laser points on the top face in one scan): {m['observable']}; of them "
                  f"{m['observable_one_piece_within_1cm']} found in one piece with the height within 1 cm. Target (every truth surface of 0.05 m2 or more): "
                  f"{'met' if m['one_piece'] == m['truth_surfaces'] else 'not met'}.", ""]
        lines += truth_table(m) + [""]
        # What the rules lose: the paper's 500 points and 10 cm beside looser settings.
        lines += ["What Trevor et al.'s rules lose (the same scans; fragments: clusters below min_points joining a surface they touch):", "",
                  "| min_points | cluster_tolerance m | fragments | found | in one piece | false | mean IoU of the found | found truth surfaces |",
                  "|---|---|---|---|---|---|---|---|"]
        for points, tolerance, fragments in ((500, 0.10, "true"), (500, 0.10, "false"), (200, 0.10, "true"), (100, 0.10, "true"), (500, 0.05, "true")):
            out = TMP / f"{dataset}_{points}_{int(tolerance * 100)}_{fragments}.h5"
            run(BIN / "semap-surfaces", "--set", f"surfaces.min_points={points}", "--set", f"surfaces.cluster_tolerance={tolerance}", "--set",
                f"surfaces.join_fragments={fragments}", "--in", f"clouds={run_dir}/preprocessed_scans", "--in", f"poses={run_dir}/registration/poses.h5",
                "--out", f"surfaces={out}")
            e = evaluate(out, run_dir, dataset)
            names = ", ".join(r["object"] for r in e["per_truth_surface"] if r["found"])
            ious = [r["iou"] for r in e["per_truth_surface"] if r["found"]]
            lines.append(f"| {points} | {tolerance} | {'yes' if fragments == 'true' else 'no'} | {e['found']} | {e['one_piece']} | {e['false_surfaces']} | "
                         f"{sum(ious) / max(1, len(ious)):.3f} | {names} |")
        lines.append("")
    lines += mosd_section() + real_cloud_section()
    (ROOT / "benchmarks/results/surfaces.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
