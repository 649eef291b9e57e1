"""Exploration benchmark, one run on this machine, into benchmarks/results/explore.md: the
exploration loop (semap-explore) with the paper's next best view against nearest frontier
(Yamauchi 1997), random poses and most fringe (no overlap term), several first poses each, in
the default generated kitchen and the IAS kitchen. Per strategy: runs reaching the target
coverage, mean scans and distance to it, final coverage, registration of every scan; the
target: nbv reaches 95 % in at least 25 % fewer scans than nearest frontier, every scan
registered within 2 cm. Timings per scan from the loop's own manifests.
Usage: /usr/bin/python3 benchmarks/run_explore.py [--kitchens default,ias] [--report-only]
(--report-only: the tables again from the runs already in runs/explore*, nothing run)"""
import argparse
import datetime
import json
import shutil
import statistics
import subprocess
from pathlib import Path

from bench_common import ROOT, fetch_data, machine

IAS = "data/real-ias-kitchen-model/christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/kitchen_model/ias_kitchen_defs"
NOTES_MARKER = "<!-- experiments below: kept by run_explore.py -->"
KITCHENS = {
    "default": ("the default generated kitchen (6 x 5 m, 26-pose laser: 28 lines x 4 sweeps)", "pipelines/explore.toml", None, "default"),
    "ias": ("the IAS kitchen (its model, 84 lines x 2 sweeps)", "pipelines/explore_ias.toml", IAS, "ias"),
}


def step_times(work):
    """Wall seconds of every step of every scan's two pipelines, by step name."""
    times = {}
    for manifest in Path(work).glob("*/run_*/scan_*/*/manifest.json"):
        for step in json.loads(manifest.read_text())["steps"]:
            if step.get("status") == "ran":
                times.setdefault(step["name"], []).append(step["wall_seconds"])
    return times


def fmt(x, digits=1):
    return "-" if x is None else f"{x:.{digits}f}"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--kitchens", default="default,ias")
    parser.add_argument("--report-only", action="store_true")
    args = parser.parse_args()
    lines = ["# Exploration benchmark (semap-explore)", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_explore.py --kitchens {args.kitchens}`",
             "- configs/explore.toml: runs per strategy from random first poses (the same for every strategy), a scan budget, a stop",
             "  below 100 fringe voxels; octree 5 cm, semap-nbv as in the paper (8 headings, 1-4 m, 100 samples)", "",
             "Coverage: the scene's surfaces sampled in 5 cm patches; a patch is observable when the laser could see it (line of",
             "sight, tilt range, beams steeper than 75 degrees to it) from a standpoint on a 0.5 m grid where the robot fits, and",
             "observed when a registered point lies on it (within 2 cm along its normal). Coverage is observed over observable,",
             "over the surfaces up to 2.2 m (`explore.coverage_max_height`: where the octree's fringe band ends, so the ceiling, which",
             "no planner looks for, is left out); the same share over every surface, the ceiling too, in the last columns.", ""]
    verdicts = []
    for kitchen in args.kitchens.split(","):
        title, pipeline, dataset, sub = KITCHENS[kitchen]
        if dataset:
            fetch_data("real-ias-kitchen-model")
        out = ROOT / "runs" / Path(pipeline).stem
        command = ["build/bin/semap-run", pipeline] + (["--dataset", dataset] if dataset else [])
        if not args.report_only:
            shutil.rmtree(out, ignore_errors=True)  # measured from scratch
            subprocess.run(command, cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
        step = json.loads((out / "manifest.json").read_text())["steps"][0]
        summary = json.loads((out / sub / "summary.json").read_text())
        runs_per = len(next(iter(summary["strategies"].values()))["runs"])
        lines += [f"## {title}", "", f"{runs_per} runs per strategy, at most {summary['max_scans']} scans; {summary['observable_patches']} observable "
                  f"patches of {summary['patches']}; `{' '.join(command)}`: {step['wall_seconds'] / 60:.1f} min for every strategy and run "
                  f"(peak {step['peak_rss_mb']:.0f} MB, the runner's manifest).", "",
                  "| strategy | runs reaching 95 % | mean scans to 95 % | mean distance to 95 % m | final coverage % (mean) | scans registered within 2 cm | worst scan error cm | scans per run | stops | runs reaching 95 % of every surface | mean scans to it |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        strategies = summary["strategies"]
        for name, s in strategies.items():
            runs = s["runs"]
            stops = sorted({r["stop"] for r in runs})
            lines.append(f"| {name} | {s['runs_reaching_target']} of {len(runs)} | {fmt(s['mean_scans_to_target'])} | {fmt(s['mean_distance_to_target_m'])} | "
                         f"{100 * s['mean_final_coverage']:.1f} | {s['scans_registered_within_2cm']} of {s['scans']} | {s['worst_scan_error_cm']:.2f} | "
                         f"{', '.join(str(len(r['scans'])) for r in runs)} | {'; '.join(stops)} | "
                         f"{s['runs_reaching_target_all_surfaces']} of {len(runs)} | {fmt(s['mean_scans_to_target_all_surfaces'])} |")
        lines.append("")
        # Coverage after each scan, mean over runs (a run that stopped keeps its last value).
        budget = summary["max_scans"]
        lines += ["Mean coverage (%) after each scan:", "", "| strategy | " + " | ".join(str(k) for k in range(1, budget + 1)) + " |",
                  "|---|" + "---|" * budget]
        for name, s in strategies.items():
            row = []
            for k in range(budget):
                values = [r["scans"][min(k, len(r["scans"]) - 1)]["coverage"] for r in s["runs"]]
                row.append(f"{100 * statistics.mean(values):.0f}")
            lines.append(f"| {name} | " + " | ".join(row) + " |")
        lines.append("")
        frontier = strategies.get("nearest_frontier")
        for planner in [n for n in strategies if n.startswith("nbv")] if frontier else []:
            nbv = strategies[planner]
            a, b = nbv["mean_scans_to_target"], frontier["mean_scans_to_target"]
            every = nbv["runs_reaching_target"] == len(nbv["runs"]) and frontier["runs_reaching_target"] == len(frontier["runs"])
            registered = nbv["scans_registered_within_2cm"] == nbv["scans"]
            if a is not None and b is not None:
                fewer = 100 * (1 - a / b)
                met = every and fewer >= 25 and registered
                verdicts.append(f"{kitchen}: {planner} {a:.1f} scans to 95 % against nearest frontier's {b:.1f}: {fewer:.0f} % fewer "
                                f"({'every run reached it' if every else 'not every run reached it'}; every {planner} scan within 2 cm: "
                                f"{'yes' if registered else 'no'}): target {'met' if met else 'not met'}")
            elif a is not None:
                # Nearest frontier never got there: its scans are a lower bound on what it needed.
                bound = min(len(r["scans"]) for r in frontier["runs"] if r["scans_to_target"] is None) + 1
                fewer = 100 * (1 - a / bound)
                verdicts.append(f"{kitchen}: {planner} {a:.1f} scans to 95 % ({nbv['runs_reaching_target']} of {len(nbv['runs'])} runs); nearest frontier "
                                f"reached it in {frontier['runs_reaching_target']} of {len(frontier['runs'])} runs (stopped: "
                                f"{'; '.join(sorted({r['stop'] for r in frontier['runs']}))}), so it needed more than {bound - 1}: at least "
                                f"{fewer:.0f} % fewer; every {planner} scan within 2 cm: {'yes' if registered else 'no'}"
                                f"{'' if len(nbv['runs']) > 1 else ' (one run: not averaged over seeds)'}")
            else:
                verdicts.append(f"{kitchen}: {planner} never reached 95 %: target not met")
        times = step_times(out / sub / "work")
        lines += ["Seconds per step of a scan (median over every scan of every run; register, octree and nbv take every scan so far):", "",
                  "| " + " | ".join(times) + " |", "|" + "---|" * len(times), "| " + " | ".join(f"{statistics.median(v):.2f}" for v in times.values()) + " |", ""]
        shutil.copy(out / sub / "coverage.png", ROOT / "benchmarks/results" / f"explore_{kitchen}.png")
        lines += [f"![coverage, {kitchen}](explore_{kitchen}.png)", ""]
    lines += ["## Target", ""] + [f"- {v}" for v in verdicts] + [""]
    # Experiments written up by hand below the marker are kept.
    results = ROOT / "benchmarks/results/explore.md"
    previous = results.read_text() if results.exists() else ""
    if NOTES_MARKER in previous:
        lines += [previous[previous.index(NOTES_MARKER):].rstrip("\n"), ""]
    results.write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
