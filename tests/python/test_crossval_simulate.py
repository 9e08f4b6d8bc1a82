"""`reach simulate` vs fmpy's `simulate_fmu` on every FMU we ship (ArmPlant, ArmPlantAnalytic,
ReachLearner) and on the pythonfmu example plant: same input file, same start values, every
output at every communication point bit-identical."""

import math
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from conftest import ROOT, fmu_path
from test_crossval_master import reach_binary

REF_IN = ROOT / "fmus" / "arm-plant" / "reference" / "ArmPlant_in.csv"


def learner_input(path):
    """Proprioception sweeping the maps, a reward now and then, trial_start at t = 0."""
    lines = ["time,shoulder,elbow,gaze_pan,gaze_tilt,reward,ability,trial_start,learning"]
    for k in range(301):
        t = k * 0.01
        lines.append(",".join(str(x) for x in [
            t, 1.2 + 0.8 * math.sin(1.5 * t), 1.0 + 0.6 * math.cos(2.0 * t), 0.1 * math.sin(t), -0.8,
            1.0 if k % 97 == 50 else 0.0, 0.1 + 0.2 * t, 1 if k == 0 else 0, 1]))
    path.write_text("\n".join(lines) + "\n")
    return path


CASES = {
    "ArmPlant": dict(inp=None, stop=4.0, start={"shoulder_start": 1.2, "elbow_start": 0.9}),
    "ArmPlantAnalytic": dict(inp=None, stop=4.0, start={"shoulder_start": 1.2, "elbow_start": 0.9}),
    "ReachLearner": dict(inp="learner", stop=3.0, start={"seed": 7}),
    "PyArmPlant": dict(inp=None, stop=2.0, start={"shoulder_start": 1.2, "elbow_start": 0.9}),
}


def compare(fmu, case, tmp_path):
    md = read_model_description(str(fmu))
    inp = learner_input(tmp_path / "in.csv") if case["inp"] == "learner" else REF_IN
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    ours = tmp_path / "reach.csv"
    cmd = [str(reach_binary()), "simulate", str(fmu), "--input", str(inp), "--output", str(ours),
           "--stop-time", str(case["stop"]), "--step", "0.01", "--quiet"]
    for k, v in case["start"].items():
        cmd += ["--start", f"{k}={v}"]
    env = dict(__import__("os").environ, REACH_PYTHON=sys.executable)
    subprocess.run(cmd, check=True, cwd=ROOT, env=env)
    inputs = np.genfromtxt(inp, delimiter=",", names=True, deletechars="")
    theirs = simulate_fmu(str(fmu), stop_time=case["stop"], output_interval=0.01, input=inputs,
                          start_values=case["start"], output=outputs)
    lines = ours.read_text().splitlines()
    header = [h.strip('"') for h in lines[0].split(",")]
    rows = [[float(x) for x in l.split(",")] for l in lines[1:]]
    assert header[0] == "time" and sorted(header[1:]) == sorted(outputs)
    assert len(rows) == len(theirs), (len(rows), len(theirs))
    for i, r in enumerate(rows):
        assert abs(r[0] - theirs["time"][i]) < 1e-9
        for j, name in enumerate(header[1:], start=1):
            assert r[j] == float(theirs[name][i]), f"{fmu.name} {name} at t={r[0]}: reach {r[j]!r} fmpy {theirs[name][i]!r}"
    return len(rows), len(outputs)


@pytest.mark.parametrize("name", ["ArmPlant", "ArmPlantAnalytic", "ReachLearner"])
def test_reach_simulate_equals_fmpy_simulate(name, tmp_path):
    n, k = compare(fmu_path(name), CASES[name], tmp_path)
    print(f"{name}: {n} rows x {k} outputs identical")


def test_reach_simulate_equals_fmpy_simulate_pythonfmu(tmp_path):
    from test_crossval_pythonfmu import SRC, build

    fmu = build(SRC, tmp_path / "fmu")
    compare(fmu, CASES["PyArmPlant"], tmp_path)
