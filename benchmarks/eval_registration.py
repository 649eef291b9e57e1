"""Registration error of a semap-register run against the simulator's truth: for every scan,
the error of map-from-scan relative to the first scan (which anchors the map at its odometry).
Reads HDF5 through h5dump (Debian's hdf5-tools), so it needs nothing beyond numpy.
Usage: /usr/bin/python3 benchmarks/eval_registration.py POSES.h5 DATASET_DIR"""
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

NUMBER = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"


def dataset_values(h5, name):
    out = subprocess.run(["h5dump", "-d", name, "-y", "-w", "0", str(h5)], check=True, capture_output=True, text=True).stdout
    data = out[out.index("DATA {") + 6:]
    return np.array([float(x) for x in re.findall(NUMBER, data[: data.index("}")])])


def planar(x, y, yaw):
    t = np.eye(4)
    t[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    t[:2, 3] = [x, y]
    return t


def main():
    poses, dataset = Path(sys.argv[1]), Path(sys.argv[2])
    estimate = dataset_values(poses, "/map_from_scan").reshape(-1, 4, 4)
    truth = [planar(*dataset_values(dataset / "truth" / f"scan_{i:03d}.h5", "/true_pose")) for i in range(len(estimate))]
    errors = []
    for i in range(1, len(estimate)):
        e = np.linalg.inv(np.linalg.inv(truth[0]) @ truth[i]) @ (np.linalg.inv(estimate[0]) @ estimate[i])
        errors.append((np.linalg.norm(e[:3, 3]) * 100, np.degrees(abs(np.arctan2(e[1, 0], e[0, 0])))))
    e = np.array(errors)
    print(f"scans {len(estimate)}: translation cm median {np.median(e[:, 0]):.2f} worst {e[:, 0].max():.2f}; "
          f"yaw deg median {np.median(e[:, 1]):.3f} worst {e[:, 1].max():.3f}")


if __name__ == "__main__":
    main()
