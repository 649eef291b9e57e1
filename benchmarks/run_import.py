"""semap-import benchmark, one run on this machine, into benchmarks/results/import.md:
1. the bag import (bench_import) on the default kitchen's bag (26 scan poses, the simulator's
   PR2 topics) from its PointCloud2 sweeps and from its LaserScan lines, beside ROS's own
   Python reader (python3-rosbag) deserialising the same messages, ratio of medians;
2. the stage end to end from the runner's manifest at 1 and 2 threads;
3. the imported scans registered against the truth, beside the same scans as the simulator
   wrote them;
4. semap's PCD reader against PCL's loadPCDFile on real files;
5. PCL's two room scans: semap-import with the NDT tutorial's guess, then every registration
   variant (pipelines/room_scans.toml), beside PCL's NDT tutorial itself;
6. every real cloud of the data mirror as a single-scan dataset (pipelines/real_cloud.toml).
Usage: /usr/bin/python3 benchmarks/run_import.py [--repetitions 5]"""
import argparse
import datetime
import json
import math
import os
import re
import statistics
import subprocess
import time
from pathlib import Path

from bench_common import ROOT, benchmark_rows, fetch_data, forced_step_timing, machine, step_wall_seconds as wall_seconds

BIN = ROOT / "build/bin"
RUN = Path("/tmp/semap_import_bench")
ROOM = ROOT / "data/real-room-scans/PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/tutorials"
MOSD = ROOT / "data/real-mosd/PointCloudLibrary/data/5c26bdd0591ba150b91858b5c9fe5e91cb39ae86/segmentation/mOSD/learn"
PCL_TEST = ROOT / "data/real-pcl-test-clouds/PointCloudLibrary/pcl/1fdb03883eab28f642e938d9bf4d317903212cb4/test"
JOB = ["benchmarks/pipelines/import_default.toml", "--out", str(RUN / "default")]

ROS_READER = """
import sys, time, rosbag
bag = rosbag.Bag(sys.argv[1])
topics = sys.argv[2].split(',')
start = time.perf_counter()
count = 0
for _, msg, _ in bag.read_messages(topics=topics):
    count += 1
print(time.perf_counter() - start, count)
"""


def run(*args, cwd=ROOT):
    subprocess.run([str(a) for a in args], cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def ros_reader_ms(bag, topics, repetitions):
    times = []
    for _ in range(repetitions):
        out = subprocess.run(["/usr/bin/python3", "-c", ROS_READER, str(bag), ",".join(topics)], check=True, capture_output=True, text=True).stdout
        times.append(float(out.split()[0]) * 1000)
    return statistics.median(times)


def map_from_scan(poses, scan=1):
    """map_from_scan of one scan from a poses file, through h5dump (the benchmarks' Python has no h5py)."""
    text = subprocess.run(["h5dump", "-d", "/map_from_scan", str(poses)], check=True, capture_output=True, text=True).stdout
    values = [float(v) for row in re.findall(r"\(\d+,\d+,\d+\):([^\n]*)", text) for v in row.replace(",", " ").split()]
    m = values[16 * scan:16 * scan + 16]
    return [m[0:4], m[4:8], m[8:12], m[12:16]]


def xy_yaw(m):
    return m[0][3], m[1][3], math.degrees(math.atan2(m[1][0], m[0][0]))


def difference(a, b):
    """Translation (cm) and rotation (deg) of a^-1 b for 4x4 rigid matrices."""
    r = [[sum(a[k][i] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    t = [sum(a[k][i] * (b[k][3] - a[k][3]) for k in range(3)) for i in range(3)]
    angle = math.degrees(math.acos(max(-1.0, min(1.0, (r[0][0] + r[1][1] + r[2][2] - 1) / 2))))
    return math.sqrt(sum(v * v for v in t)) * 100, angle


def open3d_fitness(matrix):
    """Open3D's evaluate_registration of room_scan2 onto room_scan1 (an independent judge of
    every result): (fitness, inlier RMSE cm) at 5 cm and at 15 cm."""
    import numpy
    import open3d
    first = open3d.io.read_point_cloud(str(ROOM / "room_scan1.pcd"))
    second = open3d.io.read_point_cloud(str(ROOM / "room_scan2.pcd"))
    out = []
    for radius in (0.05, 0.15):
        r = open3d.pipelines.registration.evaluate_registration(second, first, radius, numpy.array(matrix))
        out.append((r.fitness, r.inlier_rmse * 100))
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repetitions", type=int, default=5)
    args = parser.parse_args()
    RUN.mkdir(exist_ok=True)
    fetch_data("real-room-scans", "real-mosd", "real-pcl-test-clouds")
    run(BIN / "semap-run", *JOB)
    bag = RUN / "default/kitchen-default.bag"
    lines = ["# semap-import benchmarks", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_import.py --repetitions {args.repetitions}`", "- medians of the repetitions", ""]

    env = dict(os.environ, SEMAP_BENCH_BAG=str(bag), SEMAP_BENCH_ROOM_SCANS=str(ROOM), SEMAP_BENCH_ORGANIZED=str(MOSD / "learn0.pcd"))
    rows = {b["run_name"].replace("/real_time", "").replace("/iterations:1", ""): b for b in benchmark_rows(BIN / "bench_import", args.repetitions, env=env)}
    size_mb = bag.stat().st_size / 1e6
    lines += ["## 1. The bag import (bench_import, two threads for the images)", "",
              f"The default kitchen's bag: 26 scan poses of 4 sweeps, 624 images, {size_mb:.0f} MB (LZ4), written by `semap-simulate --out bag=`",
              "with `laser_fan = tilted_plane`. semap: every sweep, image and transform into raw scans in memory (tf2's BufferCore,",
              "the scans' frames, PNGs kept as they are). ROS's own Python reader (python3-rosbag's `read_messages`) deserialising",
              "the same messages and nothing more.", "",
              "| sweeps from | semap ms | scan poses | points | ROS Python reader ms (same topics) | reader / semap |", "|---|---|---|---|---|---|"]
    images = ["/prosilica/image_rect_color/compressed", "/prosilica/camera_info", "/tf", "/tf_static"]
    for arg, title, topic in ((0, "PointCloud2 sweeps", "/tilt_scanner_cloud"), (1, "LaserScan lines", "/tilt_scan")):
        ours = rows[f"semap_import_bag/laser_scans:{arg}"]
        peer = ros_reader_ms(bag, [topic] + images, args.repetitions)
        lines.append(f"| {title} | {ours['real_time']:.0f} | {ours['scans']:.0f} | {ours['points']:.0f} | {peer:.0f} | {peer / ours['real_time']:.1f} |")
    lines.append("")

    lines += ["## 2. The stage end to end (runner's manifest)", "", "semap-import reading the bag and writing the 26 raw scan files.", "",
              "| sweeps from | threads | seconds | peak MB |", "|---|---|---|---|"]
    for step, title in (("import_clouds", "PointCloud2 sweeps"), ("import_lines", "LaserScan lines")):
        for threads in (1, 2):
            seconds, memory = forced_step_timing([str(BIN / "semap-run"), *JOB], RUN / "default", step, threads, args.repetitions)
            lines.append(f"| {title} | {threads} | {seconds:.2f} | {memory:.0f} |")
    lines.append("")

    lines += ["## 3. The imported scans through the front half", "",
              "The dataset imported from the LaserScan lines, colourised, preprocessed and registered (planar ICP, the main job's",
              "settings), against the simulator's truth, beside the scans as the simulator wrote them through the same steps.", "",
              "| scans | registered | error cm median / worst | deg median / worst | odometry cm median / worst |", "|---|---|---|---|---|"]
    for title, folder in (("imported from the bag's lines", RUN / "default/registration"), ("as the simulator wrote them", RUN / "default/direct/registration")):
        m = json.loads((folder / "evaluation.json").read_text())[0]
        lines.append(f"| {title} | {m['registered']} / {len(m['fitness'])} | {m['registered_error']['median_cm']:.2f} / {m['registered_error']['worst_cm']:.2f} | "
                     f"{m['registered_error']['median_deg']:.3f} / {m['registered_error']['worst_deg']:.3f} | "
                     f"{m['odometry']['median_cm']:.2f} / {m['odometry']['worst_cm']:.2f} |")
    a, b = map_from_scan(RUN / "default/registration/poses.h5", 25), map_from_scan(RUN / "default/direct/registration/poses.h5", 25)
    cm, deg = difference(a, b)
    lines += ["", f"The last scan's registered pose, imported against direct: {cm:.4f} cm, {deg:.5f} deg apart.", ""]

    lines += ["## 4. Reading PCD files (bench_import, one thread)", "", "| file | points | semap read_pcd ms | PCL loadPCDFile ms | PCL / semap |", "|---|---|---|---|---|"]
    for arg, title in ((0, "room_scan1.pcd (binary_compressed, real laser)"), (1, "mOSD learn0.pcd (binary, organized 640 x 480, Kinect)")):
        ours, pcl = rows[f"semap_read_pcd/organized:{arg}"], rows[f"pcl_load_pcd/organized:{arg}"]
        lines.append(f"| {title} | {ours['points']:.0f} | {ours['real_time']:.1f} | {pcl['real_time']:.1f} | {pcl['real_time'] / ours['real_time']:.1f} |")
    lines.append("")

    room_run = RUN / "room_scans"
    run(BIN / "semap-run", "pipelines/room_scans.toml", "--dataset", ROOM, "--out", room_run)
    ndt = rows["pcl_ndt_tutorial"]
    ndt_m = [[ndt[f"m{r}{c}"] for c in range(4)] for r in range(3)] + [[0, 0, 0, 1]]
    comparison = {r["run"]: r for r in json.loads((room_run / "comparison.json").read_text())}
    lines += ["## 5. PCL's two room scans: imported, registered, beside PCL's NDT tutorial", "",
              "room_scan2 placed in room_scan1's frame from the tutorial's guess (x 179.4 cm, y 72.0 cm, yaw 39.71 deg): semap-import",
              "with `configs/room_scans_poses.txt`, colorize (geometry: no camera), preprocess, each registration variant",
              "(`pipelines/room_scans.toml`); PCL's tutorial as published (its parameters, bench_import's `pcl_ndt_tutorial`).",
              "Fitness and RMSE as semap-evaluate measures them (share of the scan within the overlap radius of the other after",
              "registration), and every result judged alike by Open3D's `evaluate_registration` (share of room_scan2's points within",
              "5 cm / 15 cm of room_scan1, their RMSE).", "",
              "| run | x cm | y cm | yaw deg | semap fitness | semap RMSE cm | Open3D fitness 5 cm / 15 cm | Open3D RMSE cm 5 / 15 | from PCL's NDT cm / deg | seconds |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for name in ("icp", "planar_icp", "point_to_plane", "gicp"):
        m = map_from_scan(room_run / f"{name}.h5")
        x, y, yaw = xy_yaw(m)
        cm, deg = difference(ndt_m, m)
        c = comparison[name]
        seconds = wall_seconds(room_run, name)
        (f5, r5), (f15, r15) = open3d_fitness(m)
        lines.append(f"| semap {name} | {x * 100:.1f} | {y * 100:.1f} | {yaw:.2f} | {c['fitness'][1]:.3f} | {c['rmse_m'][1] * 100:.2f} | {f5:.3f} / {f15:.3f} | "
                     f"{r5:.2f} / {r15:.2f} | {cm:.1f} / {deg:.2f} | {seconds:.2f} |")
    guess = [[math.cos(0.6931), -math.sin(0.6931), 0, 1.79387], [math.sin(0.6931), math.cos(0.6931), 0, 0.720047], [0, 0, 1, 0], [0, 0, 0, 1]]
    for title, m, extra, seconds in (("PCL NDT tutorial", ndt_m, f"PCL's score {ndt['fitness_score']:.3f}, converged {int(ndt['converged'])}", f"{ndt['real_time'] / 1000:.2f}"),
                                     ("the tutorial's guess", guess, "", "")):
        x, y, yaw = xy_yaw(m)
        cm, deg = difference(ndt_m, m)
        (f5, r5), (f15, r15) = open3d_fitness(m)
        lines.append(f"| {title} | {x * 100:.1f} | {y * 100:.1f} | {yaw:.2f} | {extra} | | {f5:.3f} / {f15:.3f} | {r5:.2f} / {r15:.2f} | {cm:.1f} / {deg:.2f} | {seconds} |")
    lines.append("")

    lines += ["## 6. Real clouds as single-scan datasets (pipelines/real_cloud.toml)", "",
              "Each cloud imported alone (an organized coloured cloud becomes its own image, intrinsics fitted), then colorize,",
              "preprocess, register (one scan), planes and surfaces (up estimated).", "",
              "| cloud | points imported | image (fitted fx) | planes | surfaces | largest surface m2 | import s | whole job s |", "|---|---|---|---|---|---|---|---|"]
    clouds = sorted(MOSD.glob("learn*.pcd"), key=lambda p: int(p.stem[5:])) + sorted(PCL_TEST.glob("*.pcd"))
    for cloud in clouds:
        out = RUN / "real" / cloud.stem
        run(BIN / "semap-run", "pipelines/real_cloud.toml", "--dataset", cloud, "--out", out)
        manifest = json.loads((out / "manifest.json").read_text())
        total = sum(wall_seconds(out, s["name"]) for s in manifest["steps"])
        info = subprocess.run(["h5dump", "-A", "-d", "/sweeps/0/points", str(out / "dataset/scans/scan_000.h5")], capture_output=True, text=True).stdout
        points = int(re.search(r"SIMPLE \{ \( (\d+), 3", info).group(1))
        intr = subprocess.run(["h5dump", "-d", "/images/0/intrinsics", str(out / "dataset/scans/scan_000.h5")], capture_output=True, text=True)
        fx = re.search(r"\(0\): ([0-9.]+)", intr.stdout)
        planes = subprocess.run(["h5dump", "-d", "/area", str(out / "planes.h5")], capture_output=True, text=True).stdout
        surfaces = subprocess.run(["h5dump", "-d", "/area", str(out / "surfaces.h5")], capture_output=True, text=True).stdout
        plane_areas = [float(v) for row in re.findall(r"\(\d+\):([^\n]*)", planes) for v in row.replace(",", " ").split()]
        surface_areas = [float(v) for row in re.findall(r"\(\d+\):([^\n]*)", surfaces) for v in row.replace(",", " ").split()]
        lines.append(f"| {cloud.name} | {points} | {fx.group(1) if fx and intr.returncode == 0 else 'none'} | {len(plane_areas)} | {len(surface_areas)} | "
                     f"{max(surface_areas) if surface_areas else 0:.2f} | {wall_seconds(out, 'import'):.2f} | {total:.1f} |")
    lines.append("")
    (ROOT / "benchmarks/results/import.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
