"""A plant written with another tool: examples/python-plant/PyArmPlant.py, built with pythonfmu
(PyPI) here, run in fmpy and trained on by `reach train --plant` (a non-Python host, which must
load libpython globally before the FMU's binary: orchestrator/fmu-host/src/pyfmu.rs)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu

from conftest import ROOT, STATED_SYSTEM
from test_crossval_master import reach_binary

SRC = ROOT / "examples" / "python-plant" / "PyArmPlant.py"

CONTRACT = {
    "ep_shoulder": ("input", "Real"), "ep_elbow": ("input", "Real"),
    "shoulder": ("output", "Real"), "elbow": ("output", "Real"),
    "shoulder_velocity": ("output", "Real"), "elbow_velocity": ("output", "Real"),
    "gaze_pan": ("output", "Real"), "gaze_tilt": ("output", "Real"),
    "fingertip_x": ("output", "Real"), "fingertip_y": ("output", "Real"), "fingertip_z": ("output", "Real"),
    "handle_contact": ("output", "Boolean"), "cup_contact": ("output", "Boolean"), "reward": ("output", "Real"),
    "shoulder_start": ("parameter", "Real"), "elbow_start": ("parameter", "Real"),
    "kp": ("parameter", "Real"), "kd": ("parameter", "Real"),
}


def build(src: Path, out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(src), "-d", str(out)], check=True,
                   capture_output=True)
    fmu = out / f"{src.stem}.fmu"
    assert fmu.exists()
    return fmu


@pytest.fixture(scope="module")
def pyplant(tmp_path_factory):
    return build(SRC, tmp_path_factory.mktemp("pythonfmu"))


def env(**extra):
    e = dict(os.environ)
    e["REACH_PYTHON"] = sys.executable
    e.update(extra)
    return e


def test_pythonfmu_plant_has_the_contract_and_runs_in_fmpy(pyplant):
    md = read_model_description(str(pyplant))
    assert md.coSimulation is not None
    vs = {v.name: (v.causality, v.type) for v in md.modelVariables}
    for name, want in CONTRACT.items():
        assert vs.get(name) == want, f"{name}: {vs.get(name)}"
    r = simulate_fmu(str(pyplant), stop_time=1.0, output_interval=0.01,
                     start_values={"ep_shoulder": 1.0, "ep_elbow": 0.5}, output=["shoulder", "elbow"])
    assert abs(r["shoulder"][-1] - 1.0) < 0.01 and abs(r["elbow"][-1] - 0.5) < 0.01


def test_reach_trains_on_the_pythonfmu_plant(pyplant, tmp_path):
    out = tmp_path / "run"
    p = subprocess.run([str(reach_binary()), "train", "--quiet", "--cycles", "3000", "--system", str(STATED_SYSTEM), "--plant", str(pyplant),
                        "--out", str(out)], cwd=ROOT, env=env(), capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = (out / "trials.csv").read_text().splitlines()[1:]
    assert sum(int(r.split(",")[3]) for r in rows) == 3000
    run = json.loads((out / "run.json").read_text())
    assert run["plant"]["model_identifier"] == "PyArmPlant"
    ev = json.loads((out / "eval.json").read_text())["conditions"]
    assert ev["before"]["valid_postures"] > 0 and len(ev["trained"]["trials"]) == 64
    # every trial started where the protocol put it (fmi2Reset + new start values work)
    first = {}
    for line in (out / "eval_before.csv").read_text().splitlines()[1:]:
        c = line.split(",")
        if c[3] == "0":
            first[c[0]] = (float(c[1]), float(c[2]), float(c[4]), float(c[5]))
    for s_deg, e_deg, s, e in first.values():
        assert abs(s - s_deg * 3.141592653589793 / 180) < 1e-12 and abs(e - e_deg * 3.141592653589793 / 180) < 1e-12


def test_without_libpython_reach_says_why(pyplant, tmp_path):
    p = subprocess.run([str(reach_binary()), "train", "--quiet", "--cycles", "10", "--system", str(STATED_SYSTEM), "--plant", str(pyplant),
                        "--out", str(tmp_path / "run")], cwd=ROOT,
                       env=env(REACH_LIBPYTHON="/nonexistent/libpython3.so"), capture_output=True, text=True)
    assert p.returncode == 1
    assert "pythonfmu FMU" in p.stderr and "REACH_LIBPYTHON" in p.stderr and "PyArmPlant.fmu" in p.stderr, p.stderr


def test_bad_pythonfmu_plant_is_refused_naming_each_mismatch(tmp_path):
    """A substitute plant from another tool with a missing variable, a wrong causality and a
    wrong type: refused before running, every mismatch named."""
    text = SRC.read_text()
    text = text.replace('self.register_variable(Boolean("cup_contact"', 'self.register_variable(Boolean("cup_touch"')
    text = text.replace('self.register_variable(Real("ep_elbow", description="Equilibrium point of the elbow muscle, rad", **inp))',
                        'self.register_variable(Real("ep_elbow", description="Equilibrium point of the elbow muscle, rad", **par))')
    text = text.replace('"kp", "kd", "upper_arm_length"', '"kp", "upper_arm_length"')
    text = text.replace("        self.kd = 40.0\n", "        self.kd = 40\n")
    text = text.replace('            self.register_variable(Real(n, **par))',
                        '            self.register_variable(Real(n, **par))\n'
                        '        self.register_variable(Integer("kd", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))')
    text = text.replace("from pythonfmu import Boolean,", "from pythonfmu import Integer, Boolean,")
    src = tmp_path / "PyArmPlant.py"
    src.write_text(text)
    bad = build(src, tmp_path / "out")
    p = subprocess.run([str(reach_binary()), "train", "--quiet", "--cycles", "10", "--system", str(STATED_SYSTEM), "--plant", str(bad),
                        "--out", str(tmp_path / "run")], cwd=ROOT, env=env(), capture_output=True, text=True)
    assert p.returncode == 1
    for msg in ["does not satisfy the ArmPlant contract", "missing variable 'cup_contact' (output Boolean)",
                "'ep_elbow' is parameter", "expected input Real", "'kd' is parameter Integer, expected parameter Real"]:
        assert msg in p.stderr, p.stderr
    assert not (tmp_path / "run" / "trials.csv").exists()
