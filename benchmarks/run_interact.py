"""Articulation benchmarks, one run on this machine, into benchmarks/results/interact.md:
1. the fit of one opening (bench_interact) beside PCL's RANSAC line and circle models;
2. semap-interact end to end on the default dataset's 17 openings (runner's manifest);
3. accuracy against the simulator's joints (default kitchen, IAS kitchen);
4. the real PR2 runs of Sturm et al.: joint type of every run, the doors' radius and axis across runs.
and the fronts' extents from the temporal difference of the scans before and after.
Usage: /usr/bin/python3 benchmarks/run_interact.py [--build build] [--repetitions 3]"""
import argparse
import datetime
import json
import math
import re
import subprocess
from pathlib import Path

from bench_common import ROOT, fetch_data, benchmark_rows, forced_step_timing, machine

REAL = "data/real-pr2-trajectories/tum-vision/articulation/3bb714fcde14b8d47977bd3b3da2c2cd13ebe685/articulation_tutorials/demo_fitting/data/mechanisms_iros_2010"
IAS_MODEL = "data/real-ias-kitchen-model/christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/kitchen_model/ias_kitchen_defs"
EXPECTED = {"drawer": "prismatic", "left_door": "revolute", "right_door": "revolute", "dishwasher": "revolute"}


def real_runs_section(bin_dir):
    """Section 4: every real PR2 run's joint type, at five seeds, and the doors' radius and axis spread."""
    lines = ["## 4. Real PR2 runs (Sturm et al., IROS 2010)", "",
              "Leave one mechanism out (datasets/splits.toml): each row is the test part of the fold that holds its mechanism out. The",
              "fit has no parameter chosen on these runs (the spacing along the path is half the stated noise, the largest radius the",
              "widest kitchen front), so every fold's test part is its row. Seeds: the type at seeds 0 to 4.", "",
              "| mechanism | runs | type right | same type at every seed | radius m min / max | axes: largest angle from their mean, deg |",
              "|---|---|---|---|---|---|"]
    total = right_total = 0
    for mechanism, expected in EXPECTED.items():
        runs = sorted((ROOT / REAL / mechanism).glob("*.log"))
        argv = [str(bin_dir / "semap-interact")]
        for r in runs:
            argv += ["--in", f"trajectory={r}"]
        # The fits at seed 0 (the default) are the row's; seeds 1 to 4 only say whether the types stay.
        fits_by_seed = []
        for seed in range(5):
            out = subprocess.run(argv + ["--out", f"articulation=/tmp/semap_{mechanism}.h5", "--seed", str(seed)], cwd=ROOT, capture_output=True,
                                 text=True, check=True).stderr
            fits_by_seed.append(re.findall(r"\] \S+: (\w+) \(.*?axis (\S+) (\S+) (\S+), (?:radius (\S+) m)?", out))
        fits = fits_by_seed[0]
        stable = all([f[0] for f in other] == [f[0] for f in fits] for other in fits_by_seed)
        right = sum(1 for f in fits if f[0] == expected)
        total += len(runs)
        right_total += right
        if expected == "revolute":
            radii = [float(f[4]) for f in fits if f[4]]
            axes = [[float(f[1]), float(f[2]), float(f[3])] for f in fits]
            mean = [sum(a[k] for a in axes) for k in range(3)]
            norm = math.sqrt(sum(v * v for v in mean))
            mean = [v / norm for v in mean]
            spread = max(math.degrees(math.acos(min(1.0, sum(a[k] * mean[k] for k in range(3))))) for a in axes)
            lines.append(f"| {mechanism} | {len(runs)} | {right} / {len(runs)} | {'yes' if stable else 'no'} | {min(radii):.3f} / {max(radii):.3f} | "
                         f"{spread:.1f} |")
        else:
            lines.append(f"| {mechanism} | {len(runs)} | {right} / {len(runs)} | {'yes' if stable else 'no'} | - | - |")
    lines += ["", f"Joint type right for {right_total} of {total} real runs (target: every run)."]
    return lines


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--repetitions", type=int, default=3)
    parser.add_argument("--real-only", action="store_true", help="rerun section 4 (the real PR2 runs) only, keeping sections 1 to 3")
    args = parser.parse_args()
    bin_dir = Path(args.build) / "bin"
    fetch_data("real-pr2-trajectories", "real-ias-kitchen-model")
    if args.real_only:
        target = ROOT / "benchmarks/results/interact.md"
        kept = target.read_text().split("## 4. Real PR2 runs")[0]
        section = real_runs_section(bin_dir)
        section.insert(2, f"Run {datetime.date.today().isoformat()} on {machine()} (`/usr/bin/python3 benchmarks/run_interact.py --real-only`).")
        section.insert(3, "")
        target.write_text(kept + "\n".join(section) + "\n")
        print("\n".join(section))
        return
    lines = ["# Articulation benchmarks (semap-interact)", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_interact.py --repetitions {args.repetitions}`", "- medians of the repetitions", ""]
    rows = {b["run_name"].replace("/real_time", ""): b for b in benchmark_rows(bin_dir / "bench_interact", args.repetitions)}
    lines += ["## 1. The fit of one opening", "",
              "A simulated door (60 cm radius, 86 degrees, 91 poses) and drawer (45 cm, 45 poses), 1 cm noise per coordinate. semap: rigid,",
              "prismatic and revolute models by RANSAC (adaptive, 99.9 %) and least squares, BIC. PCL: SACMODEL_LINE and SACMODEL_CIRCLE3D",
              "with RandomSampleConsensus (500 iterations at most, 3 cm, refined); no model choice.", "",
              "| trajectory | semap us | PCL us | PCL / semap | semap's choice |", "|---|---|---|---|---|"]
    for arg, name in ((0, "drawer"), (1, "door")):
        ours, theirs = rows[f"semap_fit/{arg}"], rows[f"pcl_fit/{arg}"]
        lines.append(f"| {name} | {ours['real_time']:.1f} | {theirs['real_time']:.1f} | {theirs['real_time'] / ours['real_time']:.1f} | "
                     f"{'revolute' if ours['revolute'] else 'prismatic'} |")
    runner = ["build/bin/semap-run", "pipelines/quickstart.toml"]
    subprocess.run(runner, cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
    seconds, memory = forced_step_timing(runner, ROOT / "runs/quickstart", "interact", 2, args.repetitions)
    lines += ["", "## 2. The stage end to end", "",
              f"semap-interact on the default dataset's 17 openings (reading the episodes and the map, fitting, differencing, resolving the fronts, writing all outputs): {seconds:.2f} s, "
              f"{memory:.0f} MB peak, 2 threads; {seconds / 17 * 1000:.0f} ms per opening (fit, difference and its front resolved in the map: the scan before registered to it) with the process start shared",
              f"(target: one interaction under 0.5 s: {'met' if seconds / 17 < 0.5 else 'not met'})."]
    subprocess.run(runner + ["--force", "evaluate_articulation"], cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
    subprocess.run(["build/bin/semap-run", "pipelines/ias_kitchen.toml", "--dataset", IAS_MODEL], cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
    lines += ["", "## 3. Against the simulator's joints", "",
              "The fit put into the world through the episode's true standpoint; axis error between the fitted and the true axis; hinge",
              "error: the fitted centre's distance from the true hinge line; range: opening distance or angle. Fronts: width and height",
              "of the front's face (its points moved along their beams onto its plane, extents trimmed by 0.5 %; a door from its fitted",
              "hinge) against the front's box; a drawer's depth as the paper measures it (its front planes' distance) against the box",
              "along the axis and against the drawer's true travel: the box is deeper (52.5 cm) than the drawer comes out (45 cm), the",
              "rest stays unseen in the carcass ([docs/interaction.md](../../docs/interaction.md)).", "",
              "| dataset | type right | axis error deg median / worst | hinge error cm median / worst | door range error deg median / worst | fronts measured | width / height / drawer depth (box) / plane distance (travel) error cm, median (worst) |",
              "|---|---|---|---|---|---|---|"]
    for label, path in (("default kitchen (17 openings)", "runs/quickstart/interaction/evaluation.json"),
                        ("IAS kitchen (22 openings)", "runs/ias_kitchen/interaction/evaluation.json")):
        m = json.loads((ROOT / path).read_text())
        lines.append(f"| {label} | {m['type_right']} / {m['interactions']} | {m['axis_error_deg']['median']:.2f} / {m['axis_error_deg']['worst']:.2f} | "
                     f"{m['hinge_error_cm']['median']:.2f} / {m['hinge_error_cm']['worst']:.2f} | "
                     f"{m['door_range_error_deg']['median']:.2f} / {m['door_range_error_deg']['worst']:.2f} | {m['fronts_measured']} / {m['interactions']} | "
                     f"{m['width_error_cm']['median']:.1f} ({m['width_error_cm']['worst']:.1f}) / {m['height_error_cm']['median']:.1f} "
                     f"({m['height_error_cm']['worst']:.1f}) / {m['drawer_depth_error_cm']['median']:.1f} ({m['drawer_depth_error_cm']['worst']:.1f}) / "
                     f"{m['drawer_plane_distance_error_cm']['median']:.1f} ({m['drawer_plane_distance_error_cm']['worst']:.1f}) |")
    lines += ["", "### Fronts resolved by opening", "",
              "semap-fronts' hypotheses (colour regions: fronts of one colour side by side are one ambiguous region) against the same",
              "hypotheses after semap-interact replaced every opened front's by the measured one (the scan before registered to the map,",
              "the motion undone, the rectangle in the front plane), both measured by semap-evaluate against the truth's doors and drawers.", "",
              "| dataset | hypotheses | ambiguous | median best IoU | IoU >= 0.9 and extents within 2 cm |", "|---|---|---|---|---|"]
    for label, run in (("default kitchen", "runs/quickstart"), ("IAS kitchen", "runs/ias_kitchen")):
        for stage, path in (("semap-fronts", "interpretation/evaluation.json"), ("after opening", "interaction/fronts_evaluation.json")):
            f = json.loads((ROOT / run / path).read_text())["fronts"]
            lines.append(f"| {label}, {stage} | {f['hypotheses']} | {f['ambiguous']} | {f['iou_median']:.2f} | {f['within_target']} / {f['truth']} |")
    subprocess.run(["build/bin/semap-run", "pipelines/interaction_sweep.toml", "--dataset", IAS_MODEL], cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
    lines += ["", "### Gripper noise and grasp slips (`pipelines/interaction_sweep.toml`)", "",
              "Refused: a grasp that slipped before the front moved 10 cm gives a not-articulated record (too little to tell a door from a",
              "drawer), not a guess.", "",
              "| setting | type right | wrong | refused | axis error deg median / worst | hinge error cm median / worst |", "|---|---|---|---|---|---|"]
    for variant, label in (("gripper-0.2cm", "default kitchen, gripper noise 0.2 cm (default)"), ("gripper-1cm", "default kitchen, 1 cm"),
                           ("gripper-2cm", "default kitchen, 2 cm"), ("slip-2pct", "default kitchen, slips 2 % per step"),
                           ("slip-5pct", "default kitchen, slips 5 % per step"), ("ias-gripper-1cm", "IAS kitchen, gripper noise 1 cm")):
        m = json.loads((ROOT / "runs/interaction_sweep" / variant / "evaluation.json").read_text())
        lines.append(f"| {label} | {m['type_right']} / {m['interactions']} | {m['type_wrong']} | {m['not_articulated']} | "
                     f"{m['axis_error_deg']['median']:.2f} / {m['axis_error_deg']['worst']:.2f} | {m['hinge_error_cm']['median']:.2f} / {m['hinge_error_cm']['worst']:.2f} |")
    lines += [""] + real_runs_section(bin_dir)
    (ROOT / "benchmarks/results/interact.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
