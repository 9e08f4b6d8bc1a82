"""The world check (C1 of docs/calibration.md, objective v2) over a grid of cup places and sizes,
without training: one `reach world` per setting on the stated system, one CSV row each.

Usage: python3 scripts/calibration/world_screen.py OUT.csv [--reach target/release/reach]
    [--system systems/paper-stated/SystemStructure.ssd] [--set plant.NAME=V ...]
"""

import argparse
import csv
import itertools
import json
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GRID = {
    "plant.cup_x": [-0.15, -0.10, -0.05, 0.0, 0.05],
    "plant.cup_y": [0.22, 0.24, 0.26, 0.28, 0.30, 0.32, 0.34, 0.36],
    "plant.cup_radius": [0.03, 0.04],
    "plant.handle_radius": [0.02, 0.03],
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--reach", default=str(ROOT / "target" / "release" / "reach"))
    ap.add_argument("--system", default=str(ROOT / "systems" / "paper-stated" / "SystemStructure.ssd"))
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    names = list(GRID)
    with open(a.out, "w", newline="") as f, tempfile.TemporaryDirectory() as tmp:
        w = csv.writer(f)
        w.writerow([n.split(".")[1] for n in names] + ["c1", "valid", "forced", "need_curve", "tip_x_90_90", "tip_y_90_90",
                                                       "hand_left", "handle_right", "start_90_90_curve", "c1_fails"])
        for values in itertools.product(*GRID.values()):
            sets = [f"{n}={v}" for n, v in zip(names, values)] + a.set
            out = Path(tmp) / "w"
            cmd = [a.reach, "world", "--quiet", "--system", a.system, "--out", str(out)]
            for s in sets:
                cmd += ["--set", s]
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                w.writerow(list(values) + ["error", "", "", "", "", "", "", "", "", r.stderr.strip().splitlines()[-1]])
                continue
            j = json.loads((out / "world.json").read_text())
            w.writerow(list(values) + [int(j["c1"]), j["valid_starts"], j["forced_starts"], j["need_curve_starts"],
                                       round(j["tip_90_90"][0], 4), round(j["tip_90_90"][1], 4), int(j["hand_left_of_cup"]),
                                       int(j["handle_right_of_cup"]), int(j["start_90_90"]["needs_curve"]), "; ".join(j["c1_fails"])])
            f.flush()


if __name__ == "__main__":
    main()
