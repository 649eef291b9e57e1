#!/usr/bin/env python3
"""The laser as it really is (issue 33): every interpretation and registration figure at three
sensors, in one table. The sensors: `ideal` (a ray caster with 1 cm Gaussian range noise),
`utm30lx` (the Hokuyo's artifacts, docs/simulator.md) and `utm30lx` with twice its range noise.
The kitchens: the default kitchen (pipelines/blodow2011.toml), the IAS kitchen
(pipelines/ias_kitchen.toml) and two generated kitchens whose seeds no test uses (8 and 9,
blodow2011 with its simulate seed changed). Each run starts from a fresh folder.
Writes benchmarks/results/noise.md.

Usage: /usr/bin/python3 benchmarks/run_noise.py [--threads 2] [--out runs/noise] [--interpretation-only]
       /usr/bin/python3 benchmarks/run_noise.py --fresh 11 12 13 14 15 16 17 [--out runs/fresh]
With --fresh the main job (the UTM-30LX preset) runs on generated kitchens of those seeds, the test part
that no rule was chosen on (datasets/splits.toml), and the table goes to benchmarks/results/fresh_kitchens.md.
With --interpretation-only each run stops after evaluate_interpretation (registration, handles, knobs and
fronts before opening; about a minute a run) and the table goes to benchmarks/results/noise_interpretation.md.
With --out elsewhere than runs/noise or runs/fresh (a tuning set: --fresh 2 3 4 5 --out /tmp/tune) the table is
written into that folder, not benchmarks/results. --report-only re-reads the table from the runs already there.
Needs: make -f Makefile.data real-ias-kitchen-model.
"""
import argparse
import datetime
import json
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_common import ROOT, fetch_data, machine  # noqa: E402

IAS_MODEL = ROOT / ("data/real-ias-kitchen-model/christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/"
                    "kitchen_model/ias_kitchen_defs")
# Each sensor with its reading: the preset's scans lose their mixed points and grazing returns in
# preprocess (as pipelines/blodow2011.toml has it), the ideal laser's keep them (as the sweeps).
SENSORS = {
    "ideal": ["simulate.sensor=ideal", "preprocess.veiling_min_angle_deg=0"],
    "utm30lx": ["simulate.sensor=utm30lx", "preprocess.veiling_min_angle_deg=10"],
    "utm30lx, twice the noise": ["simulate.sensor=utm30lx", "simulate.laser_range_sigma=0.02", "simulate.laser_range_sigma_per_m=0.001",
                                 "preprocess.veiling_min_angle_deg=10"],
}


def seeded_pipeline(seed, out):
    """blodow2011.toml with its simulate seed replaced, its config paths made absolute."""
    text = (ROOT / "pipelines/blodow2011.toml").read_text().replace("../configs/", f"{ROOT}/configs/")
    text = text.replace("seed = 1\n", f"seed = {seed}\n", 1)
    path = out / f"blodow2011-seed{seed}.toml"
    path.write_text(text)
    return path


def figures(run):
    """The table's figures of one finished run folder."""
    load = lambda p: json.loads((run / p).read_text())
    reg = load("registration/evaluation.json")[0]["registered_error"]
    interp = load("interpretation/evaluation.json")
    h, k, f = interp["handles"], interp["knobs"], interp["fronts"]
    out = {
        "registration": f"{reg['median_cm']:.2f} / {reg['worst_cm']:.2f} cm, {reg['median_deg']:.3f} deg",
        "handles": f"{h['observable_matched']} / {h['observable']} ({len(h['false'])} false), {h['centre_error_cm']['median']:.2f} cm",
        "knobs": f"{k['observable_matched']} / {k['observable']} ({len(k['false'])} false)",
        "fronts before opening": f"{f['within_target']} / {f['truth']} (IoU median {f['iou_median']:.2f})",
    }
    if not (run / "map/evaluation.json").exists():
        return out
    act, mapped = load("interaction/evaluation.json"), load("map/evaluation.json")
    c = mapped["containers"]
    out.update({
        "joints": f"{act['type_right']} / {act['interactions']}",
        "fronts in the map within 2 cm": f"{c['extents_within_2cm']} / {c['observable_fronts']}",
        "handles in the map": f"{mapped['handles']['on_the_right_front']} / {mapped['handles']['truth']} "
                              f"({mapped['handles']['on_no_truth_handle']} on none)",
    })
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", default=str(ROOT / "runs/noise"))
    parser.add_argument("--interpretation-only", action="store_true", help="stop each run after evaluate_interpretation")
    parser.add_argument("--fresh", type=int, nargs="+", metavar="SEED", help="only the preset, on these generated seeds")
    parser.add_argument("--report-only", action="store_true",
                        help="write the table from the runs already in --out (the same flags as the run), running nothing")
    args = parser.parse_args()
    if args.fresh and args.out == str(ROOT / "runs/noise"):
        args.out = str(ROOT / "runs/fresh")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.fresh:
        kitchens = [(f"generated, seed {seed}", seeded_pipeline(seed, out), []) for seed in args.fresh]
        sensors = {"utm30lx": SENSORS["utm30lx"]}
    else:
        fetch_data("real-ias-kitchen-model")
        kitchens = [("default kitchen", ROOT / "pipelines/blodow2011.toml", []),
                    ("IAS kitchen", ROOT / "pipelines/ias_kitchen.toml", ["--dataset", str(IAS_MODEL)]),
                    ("generated, seed 8", seeded_pipeline(8, out), []),
                    ("generated, seed 9", seeded_pipeline(9, out), [])]
        sensors = SENSORS
    rows = []
    for kitchen, pipeline, extra in kitchens:
        for sensor, sets in sensors.items():
            run = out / f"{kitchen}-{sensor}".replace(" ", "_").replace(",", "")
            if args.report_only:
                done = (run / "interpretation/evaluation.json").exists()
                rows.append((kitchen, sensor, figures(run), 0) if done else (kitchen, sensor, None, "not run"))
                continue
            shutil.rmtree(run, ignore_errors=True)
            argv = [str(ROOT / "build/bin/semap-run"), str(pipeline), "--out", str(run), "--threads", str(args.threads), *extra]
            for s in sets:
                argv += ["--set", s]
            # --until takes one step: the registration's evaluation first, then the interpretation's
            # (the second run reuses what the first made).
            untils = [["--until", "evaluate_registration"], ["--until", "evaluate_interpretation"]] if args.interpretation_only else [[]]
            for until in untils:
                result = subprocess.run(argv + until, cwd=ROOT, stderr=subprocess.DEVNULL)
                if result.returncode != 0:
                    break
            if result.returncode != 0:
                rows.append((kitchen, sensor, None, result.returncode))
                continue
            rows.append((kitchen, sensor, figures(run), 0))
            print(kitchen, sensor, rows[-1][2], flush=True)
    columns = ["registration", "handles", "knobs", "fronts before opening"]
    if not args.interpretation_only:
        columns += ["joints", "fronts in the map within 2 cm", "handles in the map"]
    title = ("# Held-out kitchens: the main job on generated seeds no rule was chosen on" if args.fresh
             else "# The laser as it really is: every figure at three sensors")
    flags = (" --interpretation-only" if args.interpretation_only else "") + (
        " --fresh " + " ".join(map(str, args.fresh)) if args.fresh else "")
    lines = [title, "",
             f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_noise.py --threads {args.threads}{flags}`"
             + (" (the table re-read with --report-only from the runs that command made)" if args.report_only else ""),
             "- sensors: `ideal`; `utm30lx` (docs/simulator.md, \"The laser's artifacts\"); `utm30lx` with laser_range_sigma 2 cm "
             "and 0.1 cm/m; the preset's scans read with preprocess.veiling_min_angle_deg = 10 (as pipelines/blodow2011.toml), "
             "the ideal laser's with 0", "",
             "Registration: median / worst error against the truth. Handles and knobs before opening, of the observable, with "
             "the false ones and the centre error median in the front plane. Fronts before opening: IoU 0.9 or more and extents "
             "within 2 cm. Joints: type right of the openings. The map: fronts of the observable with extents within 2 cm; "
             "handles on the right front of the truth's.", "",
             "| kitchen | sensor | " + " | ".join(columns) + " |", "|---|---|" + "---|" * len(columns)]
    for kitchen, sensor, f, code in rows:
        cells = [f[c] for c in columns] if f else [f"exit {code}"] * len(columns)
        lines.append(f"| {kitchen} | {sensor} | " + " | ".join(cells) + " |")
    name = "fresh_kitchens.md" if args.fresh else "noise_interpretation.md" if args.interpretation_only else "noise.md"
    # Runs elsewhere than the benchmark's own folders (a tuning set, a try) keep their table beside them.
    own = out.resolve() in ((ROOT / "runs/noise").resolve(), (ROOT / "runs/fresh").resolve())
    (ROOT / "benchmarks/results" / name if own else out / name).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
