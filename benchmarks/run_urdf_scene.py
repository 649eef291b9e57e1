#!/usr/bin/env python3
"""Any lab's URDF kitchen (issue 31): pipelines/urdf_scene.toml run to the end on the IAI
apartment (another lab's model, Collada meshes, two of them missing and skipped), the IAS kitchen
and a generated kitchen written out as URDF. Per scene: the exit code, the runner's end-to-end
wall, the sum of the steps' walls, the largest peak memory of a step (and which), the truth's
counts as typed from the model's structure, and what the map and the evaluations got of them.
Writes benchmarks/results/urdf_scene.md.

Usage: /usr/bin/python3 benchmarks/run_urdf_scene.py [--threads 2] [--out runs/urdf_scene]
Needs: make -f Makefile.data real-iai-apartment real-ias-kitchen-model (the runs are skipped otherwise).
"""
import argparse
import collections
import datetime
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_common import ROOT, machine, step_timing  # noqa: E402

APARTMENT = ROOT / "data/real-iai-apartment/code-iai/iai_maps/4d00cf3adcb89767d5992039af4b3a1afaf808f2/iai_apartment/urdf/apartment.urdf"
IAS = ROOT / ("data/real-ias-kitchen-model/christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/"
              "kitchen_model/ias_kitchen_defs/kitchen/ias_kitchen.urdf.xml")


def run(scene, out, threads, extra):
    start = time.monotonic()
    proc = subprocess.run([str(ROOT / "build/bin/semap-run"), str(ROOT / "pipelines/urdf_scene.toml"), "--dataset", str(scene), "--out",
                           str(out), "--threads", str(threads)] + extra, stderr=subprocess.PIPE, text=True)
    return proc.returncode, time.monotonic() - start, proc.stderr


def generated_kitchen_urdf(out):
    """A small generated kitchen with an oven (seed 3: four knobs over a bottom-hinged door), its handles and knobs
    meshes, written as URDF by the simulator (its dataset's scene.urdf and meshes/)."""
    subprocess.run([str(ROOT / "build/bin/semap-simulate"), "--config", str(ROOT / "configs/datasets/kitchen-small.toml"), "--seed", "3",
                    "--set", "simulate.mesh_fixtures=true", "--out", f"dataset={out}"], check=True, stderr=subprocess.DEVNULL)
    return out / "scene.urdf"


def figures(out):
    truth = json.loads((out / "scene/truth.json").read_text())
    count = collections.Counter(o["type"] for o in truth["objects"])
    interpretation = json.loads((out / "interpretation/evaluation.json").read_text())
    articulation = json.loads((out / "interaction/evaluation.json").read_text())
    m = json.loads((out / "map/evaluation.json").read_text())
    registration = json.loads((out / "registration/evaluation.json").read_text())[0]
    manifest = json.loads((out / "manifest.json").read_text())
    steps = [(s["name"],) + step_timing(s) for s in manifest["steps"] if s.get("status") == "ran"]
    queries = m["queries"]
    return {
        "truth": f"{count['drawer']} drawers, {count['door']} doors, {count['handle']} handles, {count['knob']} knobs, "
                 f"{count['counter_top']} counter tops, {count['unknown']} unknown",
        "opened": f"{len(truth['interactions'])} opened, {len(truth['fronts_not_opened'])} not",
        "registration": f"{registration['registered_error']['median_cm']:.2f} / {registration['registered_error']['worst_cm']:.2f} cm",
        "handles": f"{interpretation['handles']['matched']} of {interpretation['handles']['truth']} found "
                   f"({interpretation['handles'].get('observable', '-')} observable), {len(interpretation['handles']['false'])} false",
        "knobs": f"{interpretation['knobs']['matched']} of {interpretation['knobs']['truth']} found, {len(interpretation['knobs']['false'])} false",
        "joints": f"{articulation['type_right']} of {articulation['interactions']} right",
        "containers": f"{m['containers']['matched']} of {m['containers']['truth_fronts']} in the map "
                      f"({m['containers'].get('observable_fronts', '-')} observable), {m['containers']['type_right']} of "
                      f"{m['containers'].get('type_known', m['containers']['matched'])} typed right, "
                      f"{m['containers']['extents_within_2cm']} within 2 cm",
        "queries": ", ".join(f"{q}: {'equal' if a.get('equal_where_observable', a.get('equal')) else 'not equal'}" for q, a in queries.items()),
        "steps_wall": sum(s[1] for s in steps),
        "peak": max(steps, key=lambda s: s[3]),
        "simulate": [s for s in steps if s[0] == "simulate"][0][1],
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "runs/urdf_scene"))
    args = ap.parse_args()
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    scenes = [("IAI apartment", "apartment", APARTMENT, ["--set", "simulate.skip_missing_meshes=true"]), ("IAS kitchen", "ias", IAS, []),
              ("generated kitchen (kitchen-small, seed 3, an oven, mesh handles and knobs, as URDF)", "generated",
               generated_kitchen_urdf(out / "generated-dataset"), [])]
    rows = []
    for name, folder, scene, extra in scenes:
        if not scene.exists():
            rows.append((name, None, f"not run: {scene} is missing (make -f Makefile.data ...)"))
            continue
        run_dir = out / folder
        code, wall, stderr = run(scene, run_dir, args.threads, extra)
        rows.append((name, (code, wall, figures(run_dir) if code == 0 else None), stderr.strip().splitlines()[-1:] if code else ""))

    lines = ["# Any lab's URDF kitchen: pipelines/urdf_scene.toml to the end", "",
             f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_urdf_scene.py --threads {args.threads}`",
             "- job: `build/bin/semap-run pipelines/urdf_scene.toml --dataset FILE.urdf` (32 scan poses, 84 lines in 2 sweeps, every front "
             "with a handle opened where the robot finds a place to stand); the apartment with `--set simulate.skip_missing_meshes=true`",
             "", "| scene | exit | end to end s | simulate s | steps' walls s | largest peak (step) |", "|---|---|---|---|---|---|"]
    for name, result, note in rows:
        if result is None or result[2] is None:
            lines.append(f"| {name} | {result[0] if result else '-'} | - | - | - | {note} |")
            continue
        code, wall, f = result
        lines.append(f"| {name} | {code} | {wall:.1f} | {f['simulate']:.1f} | {f['steps_wall']:.1f} | {f['peak'][3]:.0f} MB ({f['peak'][0]}) |")
    lines += ["", "| scene | truth (typed from structure) | fronts | registration median / worst | handles | knobs | joints | "
              "containers | queries (where observable) |", "|---|---|---|---|---|---|---|---|---|"]
    for name, result, _ in rows:
        if result and result[2]:
            f = result[2]
            lines.append(f"| {name} | {f['truth']} | {f['opened']} | {f['registration']} | {f['handles']} | {f['knobs']} | {f['joints']} | "
                         f"{f['containers']} | {f['queries']} |")
    lines += ["", "Scan poses are chosen on the simulator's 5 cm floor grid (a PR2 fits in a flat's 0.95 m aisles), the walls added "
              "around a model stand right behind its own walls and behind furniture whose backs face them (no strip to park a robot "
              "in), and each scan's registration starts from the last registered scan carried on by one leg's odometry. The day "
              "before (10 cm grid, absolute odometry guesses) the apartment had 10 of 27 handles (12 observable) and 15 of 34 fronts "
              "in the map. The generated kitchen's figures still swing with where its 32 random poses fall.", ""]
    target = ROOT / "benchmarks/results/urdf_scene.md"
    target.write_text("\n".join(lines))
    print(target.read_text())


if __name__ == "__main__":
    main()
