"""Semantic map benchmarks, one run on this machine, into benchmarks/results/map.md:
1. the kernels (bench_map): assembling the map, OWL and URDF exports, the queries;
2. semap-map, semap-export and semap-query end to end (runner's manifest), beside the real
   clients reading the same OWL file: rapper parsing it, SWI-Prolog answering the paper's queries;
3. the maps of the default kitchen, six more generated kitchens (pipelines/map_sweep.toml, the
   generator's seeds 0, 2 to 5 and 7) and the IAS kitchen against the simulator's truth;
4. the IAS kitchen's map beside KnowRob's reference map of it (counts per class; matched
   containers' size and position), a reference from the same lab, not survey truth.
Usage: /usr/bin/python3 benchmarks/run_map.py [--build build] [--repetitions 3]"""
import argparse
import datetime
import json
import math
import re
import statistics
import subprocess
import time
from collections import Counter
from pathlib import Path

from bench_common import ROOT, benchmark_rows, fetch_data, forced_step_timing, machine

IAS_MODEL = "data/real-ias-kitchen-model/christian-rauch/tum-ros-pkg-code/f38da8990102358c709aa39ea735f1e86236d4d4/kitchen_model/ias_kitchen_defs"
REFERENCE = "data/real-knowrob-map/knowrob/knowrob/74e3e54a3c7896c7b580fdac6c49941d724a0668/knowrob_map_data/owl/ias_semantic_map.owl"
KNOWROB = "http://ias.cs.tum.edu/kb/knowrob.owl#"
RDF_TYPE = "<http://www.w3.org/1999/02/22-rdf-syntax-ns#type>"


def triples(owl):
    """(subject, predicate, object) of an RDF/XML file, parsed by rapper."""
    out = subprocess.run(["rapper", "-q", "-i", "rdfxml", "-o", "ntriples", str(owl)], capture_output=True, text=True, check=True).stdout
    rows = []
    for line in out.splitlines():
        m = re.match(r'(\S+) (\S+) (.*) \.$', line)
        if m:
            rows.append(m.groups())
    return rows


def objects_with_poses(owl):
    """Per individual: its class, its sizes and its position (m03, m13, m23 of its pose)."""
    rows = triples(owl)
    cls, value, acted, at = {}, {}, {}, {}
    for s, p, o in rows:
        if p == RDF_TYPE and o.startswith("<" + KNOWROB):
            cls.setdefault(s, o[len(KNOWROB) + 1:-1])
        elif p.startswith("<" + KNOWROB):
            name = p[len(KNOWROB) + 1:-1]
            if name == "objectActedOn":
                acted[s] = o
            elif name == "eventOccursAt":
                at[s] = o
            elif o.startswith('"'):
                value.setdefault(s, {})[name] = float(o[1:o.index('"', 1)])
    pose = {acted[e]: value.get(at[e], {}) for e in acted if e in at}
    objects = {}
    for s, c in cls.items():
        v = value.get(s, {})
        m = pose.get(s, {})
        objects[s] = {"class": c, "depth": v.get("depthOfObject"), "width": v.get("widthOfObject"), "height": v.get("heightOfObject"),
                      "position": (m.get("m03"), m.get("m13"), m.get("m23")) if "m03" in m else None}
    return objects


def timed(argv, repetitions):
    seconds = []
    for _ in range(repetitions):
        start = time.perf_counter()
        subprocess.run(argv, cwd=ROOT, check=True, capture_output=True)
        seconds.append(time.perf_counter() - start)
    return statistics.median(seconds)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    bin_dir = Path(args.build) / "bin"
    fetch_data("real-ias-kitchen-model", "real-knowrob-map")
    quick = ["build/bin/semap-run", "pipelines/quickstart.toml"]
    ias = ["build/bin/semap-run", "pipelines/ias_kitchen.toml", "--dataset", IAS_MODEL]
    subprocess.run(quick, cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
    subprocess.run(ias, cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
    subprocess.run(["build/bin/semap-run", "pipelines/map_sweep.toml"], cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
    lines = ["# Semantic map benchmarks (semap-map, semap-export, semap-query)", "", f"- date: {datetime.date.today().isoformat()}",
             f"- machine: {machine()}", f"- command: `/usr/bin/python3 benchmarks/run_map.py --repetitions {args.repetitions}`",
             "- medians of the repetitions", ""]
    rows = {b["run_name"].replace("/real_time", ""): b for b in benchmark_rows(bin_dir / "bench_map", args.repetitions)}
    lines += ["## 1. Kernels on the default kitchen's inputs", "", "| kernel | us |", "|---|---|"]
    for name, label in (("assemble", "assemble the map (68 objects)"), ("owl", "OWL-DL export"), ("urdf", "URDF export"),
                        ("queries", "class query and the paper's three")):
        lines.append(f"| {label} | {rows[name]['real_time']:.0f} |")
    lines += ["", "## 2. The stages end to end, and the real clients of the same file", "",
              "| run | semap-map s | semap-export s | semap-query s | rapper parses the OWL s | SWI-Prolog loads it and answers the three queries s |",
              "|---|---|---|---|---|---|"]
    for label, runner, run_dir in (("default kitchen", quick, "runs/quickstart"), ("IAS kitchen", ias, "runs/ias_kitchen")):
        steps = [forced_step_timing(runner, ROOT / run_dir, step, 2, args.repetitions)[0] for step in ("map", "export", "query")]
        owl = ROOT / run_dir / "map/map.owl"
        rapper = timed(["rapper", "-q", "-c", "-i", "rdfxml", str(owl)], args.repetitions)
        prolog = timed(["swipl", "tools/prolog/map_queries.pl", str(owl)], args.repetitions)
        lines.append(f"| {label} | {steps[0]:.2f} | {steps[1]:.2f} | {steps[2]:.2f} | {rapper:.2f} | {prolog:.2f} |")
    lines += ["", "## 3. Against the simulator's truth (`semap-evaluate --in map=`)", "",
              "Containers matched through their front to the truth front they open by; type by the evidence (bottom hinge and",
              "knobs: oven; bottom hinge: dishwasher; side hinge, 1.2 m tall or more: refrigerator). Front extents against the truth",
              "front's face; handles whose centre lies on a truth handle's box; the queries answered on the map and on a map of the",
              "truth's own objects, compared as truth fronts.", "",
              "| dataset | containers / truth fronts | type right | width / height error cm median (worst) | within 2 cm | handles on a truth handle / on the right front / on none | 2+ handles equal | handle and knob equal | counter tops and tables equal |",
              "|---|---|---|---|---|---|---|---|---|"]
    evaluated = [("default kitchen", "runs/quickstart")] + [(f"generated kitchen, seed {seed}", f"runs/map_sweep/seed-{seed}") for seed in (0, 2, 3, 4, 5, 7)] + \
        [("IAS kitchen", "runs/ias_kitchen")]
    for label, run_dir in evaluated:
        m = json.loads((ROOT / run_dir / "map/evaluation.json").read_text())
        c, h, q = m["containers"], m["handles"], m["queries"]
        yes = lambda v: "yes" if v else "no"
        lines.append(f"| {label} | {c['matched']} / {c['truth_fronts']} | {c['type_right']} | {c['width_error_cm']['median']:.1f} ({c['width_error_cm']['worst']:.1f}) / "
                     f"{c['height_error_cm']['median']:.1f} ({c['height_error_cm']['worst']:.1f}) | {c['extents_within_2cm']} | {h['in_map']} / {h['on_the_right_front']} / "
                     f"{h['on_no_truth_handle']} | {yes(q['doors_with_two_or_more_handles']['equal'])} | {yes(q['containers_with_handle_and_knob']['equal'])} | "
                     f"{yes(q['counter_tops_and_tables']['equal'])} |")
    for label, run_dir in evaluated:
        m = json.loads((ROOT / run_dir / "map/evaluation.json").read_text())
        lines += ["", f"{label}, horizontal surfaces:", "", "| truth surface | truth's answer | map surface | map's answer | depth / width / height error cm |",
                  "|---|---|---|---|---|"]
        for s in m["surfaces"]:
            errors = f"{s['depth_error_cm']:.1f} / {s['width_error_cm']:.1f} / {s['height_error_cm']:.1f}" if "depth_error_cm" in s else "-"
            lines.append(f"| {s['truth']} | {s['truth_answer']} | {s.get('map', 'not found')} | {s.get('map_answer', '-')} | {errors} |")
        q = m["queries"]
        for name in ("doors_with_two_or_more_handles", "containers_with_handle_and_knob"):
            lines.append(f"\n{name}: map {', '.join(q[name]['map']) or 'none'}; truth {', '.join(q[name]['truth']) or 'none'}.")
    # 4. Beside KnowRob's reference map of the IAS kitchen.
    ours = objects_with_poses(ROOT / "runs/ias_kitchen/map/map.owl")
    reference = objects_with_poses(ROOT / REFERENCE)
    ours_count = Counter(o["class"] for o in ours.values())
    ref_count = Counter(o["class"] for o in reference.values())
    lines += ["", "## 4. The IAS kitchen's map beside KnowRob's reference map", "",
              "The reference (knowrob_map_data/owl/ias_semantic_map.owl, 2010) is a map of the same kitchen by the same lab, not",
              "survey truth: reported, not tuned to. Individuals per class:", "", "| class | semap | reference |", "|---|---|---|"]
    for c in sorted(set(ours_count) | set(ref_count)):
        if c in ("RotationMatrix3D", "SemanticMapPerception", "Vector"):
            continue
        lines.append(f"| {c} | {ours_count.get(c, 0)} | {ref_count.get(c, 0)} |")
    # Matched containers. The reference has its own frame: ours (put into the model's world) are
    # aligned to it by a rigid motion in the floor plane, estimated from the containers' centres
    # (nearest neighbours and a least-squares fit, from the four quarter turns about their centroids).
    world = world_from_map(ROOT / "runs/ias_kitchen")
    containers = ("Drawer", "Cupboard", "Oven", "Dishwasher", "Refrigerator")
    refs = [r for r in reference.values() if r["class"] in containers and r["position"] and None not in r["position"]]
    mine = [dict(o, position=apply(world, o["position"])) for o in ours.values() if o["class"] in containers and o["position"]]
    motion, rms = align_2d([o["position"] for o in mine], [r["position"] for r in refs])
    rows = []
    for o in mine:
        p = transform_2d(motion, o["position"])
        best = min(refs, key=lambda r: math.dist(p, r["position"]))
        rows.append((math.dist(p, best["position"]), o, best))
    close = [r for r in rows if r[0] < 0.15]
    lines += ["", f"Our {len(mine)} containers, put into the model's world and aligned to the reference's frame in the floor plane "
              f"(a turn of {math.degrees(motion[0]):.1f} degrees and a shift of {math.hypot(motion[1], motion[2]):.2f} m; "
              f"nearest-neighbour RMS {rms * 100:.1f} cm): {len(close)} have a reference container within 15 cm.", ""]
    if close:
        lines += ["| ours | reference | centre distance cm | depth / width / height ours m | reference m |", "|---|---|---|---|---|"]
        for d, o, r in sorted(close, key=lambda x: x[0]):
            fmt = lambda v: "-" if v is None else f"{v:.3f}"
            lines.append(f"| {o['class']} | {r['class']} | {d * 100:.1f} | {fmt(o['depth'])} / {fmt(o['width'])} / {fmt(o['height'])} | "
                         f"{fmt(r['depth'])} / {fmt(r['width'])} / {fmt(r['height'])} |")
    (ROOT / "benchmarks/results/map.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def world_from_map(run_dir):
    """The world from the map frame as semap-evaluate put it (the first scan's true pose against its registered pose)."""
    m = json.loads((run_dir / "map/evaluation.json").read_text())["world_from_map"]
    return [m[0:3], m[4:7], m[8:11]], [m[3], m[7], m[11]]


def transform_2d(motion, p):
    yaw, tx, ty = motion
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * p[0] - s * p[1] + tx, s * p[0] + c * p[1] + ty, p[2])


def align_2d(source, target):
    """Rigid motion (yaw, tx, ty) taking source points onto target points in x, y: nearest neighbours and a
    least-squares fit, iterated, from four starting turns; the best by RMS of the nearest distances."""
    def rms_of(motion):
        return math.sqrt(statistics.mean(min(math.dist(transform_2d(motion, p)[:2], q[:2]) for q in target) ** 2 for p in source))
    best = None
    sx, sy = statistics.mean(p[0] for p in source), statistics.mean(p[1] for p in source)
    qx, qy = statistics.mean(q[0] for q in target), statistics.mean(q[1] for q in target)
    for start in range(4):
        yaw = start * math.pi / 2
        c, s = math.cos(yaw), math.sin(yaw)
        motion = (yaw, qx - (c * sx - s * sy), qy - (s * sx + c * sy))
        for _ in range(30):
            pairs = [(p, min(target, key=lambda q: math.dist(transform_2d(motion, p)[:2], q[:2]))) for p in source]
            mx, my = statistics.mean(p[0] for p, _ in pairs), statistics.mean(p[1] for p, _ in pairs)
            nx, ny = statistics.mean(q[0] for _, q in pairs), statistics.mean(q[1] for _, q in pairs)
            a = sum((p[0] - mx) * (q[1] - ny) - (p[1] - my) * (q[0] - nx) for p, q in pairs)
            b = sum((p[0] - mx) * (q[0] - nx) + (p[1] - my) * (q[1] - ny) for p, q in pairs)
            yaw = math.atan2(a, b)
            c, s = math.cos(yaw), math.sin(yaw)
            motion = (yaw, nx - (c * mx - s * my), ny - (s * mx + c * my))
        r = rms_of(motion)
        if best is None or r < best[1]:
            best = (motion, r)
    return best


def apply(t, p):
    r, x = t
    return tuple(sum(r[i][k] * p[k] for k in range(3)) + x[i] for i in range(3))


if __name__ == "__main__":
    main()
