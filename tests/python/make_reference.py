"""Writes ArmPlant's reference result in the FMI Cross-Check form:
fmus/arm-plant/reference/ArmPlant_in.csv, ArmPlant_ref.csv and ArmPlant_ref.opt.

The input is a piecewise-constant EP sequence that starts on the left of the cup, swings
through the cup (the arm is stopped and deflected by it: cup_contact), then sweeps out to
the right past the handle (handle_contact) and comes back towards the handle. The result
is computed with fmpy's simulate_fmu, so any importer can be checked against it;
test_armplant.py regenerates it and compares.

Usage: .venv/bin/python tests/python/make_reference.py [--fmu target/fmu/ArmPlant.fmu]
"""

import argparse
import math
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu
from fmpy.util import write_csv

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "fmus" / "arm-plant" / "reference"
START, STOP, STEP = 0.0, 4.0, 0.01
# (time s, EP shoulder deg, EP elbow deg): hold, into the cup, out to the right, back to the handle
SEQUENCE = [(0.0, 90, 90), (0.5, 24, 97), (1.5, 5, 60), (2.5, 12, 103)]
OUTPUTS = ["shoulder", "elbow", "shoulder_velocity", "elbow_velocity", "gaze_pan", "gaze_tilt",
           "fingertip_x", "fingertip_y", "fingertip_z", "handle_contact", "cup_contact", "reward"]


def input_signal():
    """Piecewise constant: a value change at t is written as two rows (t - 1e-9, t)."""
    rows = []
    for i, (t, s, e) in enumerate(SEQUENCE):
        rows.append((t, math.radians(s), math.radians(e)))
        nxt = SEQUENCE[i + 1][0] if i + 1 < len(SEQUENCE) else STOP
        rows.append((nxt - 1e-9 if i + 1 < len(SEQUENCE) else STOP, math.radians(s), math.radians(e)))
    return np.array(rows, dtype=[("time", float), ("ep_shoulder", float), ("ep_elbow", float)])


def simulate(fmu, inp):
    return simulate_fmu(str(fmu), start_time=START, stop_time=STOP, output_interval=STEP, input=inp, output=OUTPUTS)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "ArmPlant.fmu"))
    a = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    inp = input_signal()
    res = simulate(a.fmu, inp)
    write_csv(str(OUT / "ArmPlant_in.csv"), inp)
    # Booleans as 0/1: the cross-check CSV format is numeric
    ref = np.array([tuple(float(x) for x in row) for row in res],
                   dtype=[(n, float) for n in res.dtype.names])
    write_csv(str(OUT / "ArmPlant_ref.csv"), ref)
    (OUT / "ArmPlant_ref.opt").write_text(
        f"StartTime,{START}\nStopTime,{STOP}\nStepSize,{STEP}\nRelTol,1e-6\n")
    cup = res["time"][np.argmax(res["cup_contact"])] if res["cup_contact"].any() else None
    handle = res["time"][np.argmax(res["handle_contact"])] if res["handle_contact"].any() else None
    print(f"wrote {OUT}: {len(res)} rows, first cup contact {cup} s, first handle contact {handle} s")


if __name__ == "__main__":
    main()
