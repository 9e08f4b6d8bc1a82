"""Writes ArmPlant's reference result in the FMI Cross-Check form:
fmus/arm-plant/reference/ArmPlant_in.csv, ArmPlant_ref.csv and ArmPlant_ref.opt;
with --learner-input only the reference input of ReachLearner,
fmus/reach-learner/reference/ReachLearner_in.csv (no FMU needed).

The input is a piecewise-constant EP sequence that starts on the left of the cup, swings
through the cup (the arm is stopped and deflected by it: cup_contact), then sweeps out to
the right past the handle (handle_contact) and comes back towards the handle. The result
is computed with fmpy's simulate_fmu, so any importer can be checked against it;
test_armplant.py regenerates it and compares.

ReachLearner_in.csv: 3 s of piecewise-constant proprioception (six postures, 0.5 s each),
a fixed gaze, one reward pulse (1.5-1.6 s), trial starts on the first step and at 2 s,
ability 0.3, learning on. test_fmi3.py simulates both versions of the learner on it.

Usage: .venv/bin/python tests/python/make_reference.py [--fmu target/fmu/ArmPlant.fmu] [--learner-input]
"""

import argparse
import math
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu
from fmpy.util import write_csv

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "fmus" / "arm-plant" / "reference"
LEARNER_OUT = ROOT / "fmus" / "reach-learner" / "reference"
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


# (time s, shoulder deg, elbow deg, reward, trial_start): value changes as two rows 1e-9 s apart
LEARNER_STOP = 3.0
LEARNER_SEQUENCE = [(0.0, 90, 80, 0, 1), (0.01, 90, 80, 0, 0), (0.5, 60, 100, 0, 0), (1.0, 40, 120, 0, 0),
                    (1.5, 40, 120, 1, 0), (1.6, 70, 60, 0, 0), (2.0, 100, 90, 0, 1), (2.01, 100, 90, 0, 0),
                    (2.5, 120, 40, 0, 0)]


def learner_input_signal():
    """ReachLearner's reference input (piecewise constant, like ArmPlant_in.csv)."""
    names = ["shoulder", "elbow", "gaze_pan", "gaze_tilt", "reward", "trial_start", "ability", "learning"]
    rows = []
    for i, (t, s, e, r, start) in enumerate(LEARNER_SEQUENCE):
        row = (math.radians(s), math.radians(e), 0.0, -0.5, float(r), float(start), 0.3, 1.0)
        last = i + 1 == len(LEARNER_SEQUENCE)
        rows.append((t,) + row)
        rows.append((LEARNER_STOP if last else LEARNER_SEQUENCE[i + 1][0] - 1e-9,) + row)
    return np.array(rows, dtype=[("time", float)] + [(n, float) for n in names])


def simulate(fmu, inp):
    return simulate_fmu(str(fmu), start_time=START, stop_time=STOP, output_interval=STEP, input=inp, output=OUTPUTS)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "ArmPlant.fmu"))
    ap.add_argument("--learner-input", action="store_true", help="write only ReachLearner_in.csv")
    a = ap.parse_args()
    if a.learner_input:
        LEARNER_OUT.mkdir(parents=True, exist_ok=True)
        write_csv(str(LEARNER_OUT / "ReachLearner_in.csv"), learner_input_signal())
        print(f"wrote {LEARNER_OUT / 'ReachLearner_in.csv'}")
        return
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
