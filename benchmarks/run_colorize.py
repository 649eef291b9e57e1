"""Colourisation benchmark: the kernel on one default scan pose (Google Benchmark) and the whole
default dataset through semap-run (26 poses: reading, PNG decoding, colouring, writing), at 1
and 2 threads. No peer colours laser points from posed images, so there is no ratio to quote.
Writes benchmarks/results/colorize.md.
Usage: /usr/bin/python3 benchmarks/run_colorize.py [--build build] [--repetitions 3]"""
import argparse
import datetime
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_common import ROOT, forced_step_timing, kernel_medians, machine


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=str(ROOT / "build"))
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    build = Path(args.build)
    k = kernel_medians(build / "bin" / "bench_colorize", max(args.repetitions, 5))
    e2e = {}
    with tempfile.TemporaryDirectory() as tmp:
        pipeline = Path(tmp) / "colorize.toml"
        pipeline.write_text("[[steps]]\nname = \"simulate\"\nstage = \"simulate\"\nseed = 1\n"
                            f"config = \"{ROOT / 'configs/datasets/kitchen-default.toml'}\"\nout = {{ dataset = \"kitchen-default\" }}\n"
                            "[[steps]]\nname = \"colorize\"\nstage = \"colorize\"\nin = { dataset = \"kitchen-default\" }\n"
                            "out = { clouds = \"colourised\" }\n")
        runner = [str(build / "bin" / "semap-run"), str(pipeline), "--out", tmp]
        subprocess.run(runner, check=True, stderr=subprocess.DEVNULL)
        for threads in (1, 2):
            e2e[threads] = forced_step_timing(runner, tmp, "colorize", threads, args.repetitions)
    lines = ["# Colourisation benchmark", "", f"- date: {datetime.date.today().isoformat()}", f"- machine: {machine()}",
             f"- command: `/usr/bin/python3 benchmarks/run_colorize.py --repetitions {args.repetitions}`",
             "- data: the default generated kitchen; one pose has about 121 000 points and 24 images of 640x480; medians", "",
             "| job | threads | milliseconds |", "|---|---|---|"]
    for t in (1, 2):
        lines.append(f"| colour one pose (depth buffers, projection, averaging) | {t} | {k[f'semap_colorize/{t}']:.1f} |")
    lines.append(f"| decode its 24 PNG images | 1 | {k['decode_images']:.1f} |")
    lines += ["", "## End to end: `semap-colorize` on the default dataset (26 poses, semap-run manifest)", "",
              "| threads | seconds | peak memory MB |", "|---|---|---|"]
    for t in (1, 2):
        lines.append(f"| {t} | {e2e[t][0]:.1f} | {e2e[t][1]:.0f} |")
    lines += ["", "No peer: PCL and Open3D have no function that colours laser points from posed camera images, so there is no",
              "ratio of medians for this stage. The stage decodes the images of a pose in parallel; the kernel row decodes them on one thread."]
    out = ROOT / "benchmarks/results/colorize.md"
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())


if __name__ == "__main__":
    sys.exit(main())
