"""A second, independent importer: libcosim (the Open Simulation Platform's C++ co-simulation
library, through libcosimpy; it loads FMUs with FMI Library and shares no code with fmpy or
the `fmi` crate) runs our FMUs and our system files.

- each shipped FMU alone under libcosim (fixed step 0.01 s, inputs set by an override
  manipulator before each step, every output read after it) equals `reach simulate` on the
  same input, bit for bit;
- `systems/paper` under libcosim equals `reach run --jacobi` of the same system, every
  connector at every step (libcosim's fixed-step algorithm steps all components from the
  previous step's outputs: Jacobi);
- libcosim applies the parameters of our system files (component-level bindings to
  plant.ssv and learner.ssv), read back through its observer; so does fmpy's SSP runner
  with the flat parameter set `reach export-ssp --ssv` writes.

libcosimpy is pinned in requirements.lock; without it these tests skip, except in strict
mode (CI or REACH_STRICT_TESTS=1), where they fail.
"""

import csv
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, fmu_path, need_tool
from test_crossval_master import reach_binary

try:
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    HAVE = True
except ImportError as e:  # pragma: no cover - the strict check below reports it
    HAVE = False
    WHY = str(e)


@pytest.fixture(autouse=True)
def need_libcosim():
    need_tool("libcosimpy", HAVE, "" if HAVE else WHY)


DT_NS = 10_000_000  # 0.01 s
STEPS = 200


def value_of(obs, index, v):
    if v.type == CosimVariableType.REAL.value:
        return obs.last_real_values(index, [v.reference])[0]
    if v.type == CosimVariableType.BOOLEAN.value:
        return int(obs.last_boolean_values(index, [v.reference])[0])
    return obs.last_integer_values(index, [v.reference])[0]


def inputs_for(name: str):
    """Per-step input signals (one row per communication point, so that reach's linear
    interpolation gives exactly these values at each step's start)."""
    t = np.arange(STEPS + 1) * 0.01
    if name == "ReachLearner":
        return t, {
            "shoulder": 1.2 + 0.6 * np.sin(3 * t),
            "elbow": 1.0 + 0.5 * np.cos(2 * t),
            "gaze_pan": 0.1 + 0.0 * t,
            "gaze_tilt": -0.4 + 0.0 * t,
            "reward": (np.abs(t - 1.0) < 0.005).astype(float),
            "ability": 0.1 + 0.4 * t,
            "trial_start": (t < 0.005).astype(float),
            "learning": np.ones_like(t),
        }
    return t, {"ep_shoulder": 1.2 + 0.6 * np.sin(3 * t), "ep_elbow": 1.0 + 0.5 * np.cos(2 * t)}


def write_input(path: Path, t, signals, types):
    with open(path, "w") as f:
        f.write(",".join(['"time"'] + [f'"{n}"' for n in signals]) + "\n")
        for k in range(len(t)):
            cells = [repr(float(t[k]))]
            for n, x in signals.items():
                cells.append(("true" if x[k] > 0.5 else "false") if types[n] == CosimVariableType.BOOLEAN.value else repr(float(x[k])))
            f.write(",".join(cells) + "\n")


# Both masters step with h = t_{k+1} - t_k, but of different time points: libcosim counts
# integer nanoseconds and converts t_k = k * 10^7 / 10^9, reach (like fmpy) computes
# t_k = t_0 + k * 0.01; the two differ in the last bit at some k, and so do the step sizes
# (measured: an fmpy driver with libcosim's t_k and h reproduces libcosim bit for bit).
# ArmPlant (a whole number of 0.01 s physics steps per call) and ReachLearner (one update
# per call) do not see it; ArmPlantAnalytic integrates its ODE over the h it is given and
# differs in the last bits: compared to 1e-12 relative, and the difference must appear.
EXACT = {"ArmPlant": True, "ReachLearner": True, "ArmPlantAnalytic": False}


@pytest.mark.parametrize("name", ["ArmPlant", "ArmPlantAnalytic", "ReachLearner"])
def test_each_fmu_alone_equals_reach_simulate(name, tmp_path):
    fmu = str(fmu_path(name))
    ex = CosimExecution.from_step_size(step_size=DT_NS)
    i = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="fmu"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    man = CosimManipulator.create_override()
    ex.add_manipulator(man)
    var = {v.name.decode(): v for v in ex.slave_variables(i)}
    outputs = [n for n, v in var.items() if v.causality == CosimVariableCausality.OUTPUT.value]
    t, signals = inputs_for(name)
    write_input(tmp_path / "in.csv", t, signals, {n: var[n].type for n in signals})
    subprocess.run([str(reach_binary()), "simulate", fmu, "--input", str(tmp_path / "in.csv"), "--output",
                    str(tmp_path / "reach.csv"), "--stop-time", str(STEPS * 0.01), "--quiet"], check=True, cwd=ROOT)
    ref = list(csv.DictReader(open(tmp_path / "reach.csv")))
    assert len(ref) == STEPS + 1
    compared, inexact = 0, 0
    for k in range(STEPS):
        for n, x in signals.items():
            v = var[n]
            if v.type == CosimVariableType.BOOLEAN.value:
                man.slave_boolean_values(i, [v.reference], [bool(x[k] > 0.5)])
            else:
                man.slave_real_values(i, [v.reference], [float(x[k])])
        ex.step()
        for n in outputs:
            ours, theirs = float(ref[k + 1][n]), value_of(obs, i, var[n])
            if EXACT[name]:
                assert theirs == ours, f"{name}.{n} at step {k + 1}"
            else:
                assert theirs == pytest.approx(ours, rel=1e-12, abs=1e-15), f"{name}.{n} at step {k + 1}"
                inexact += theirs != ours
            compared += 1
    assert compared == STEPS * len(outputs) and len(outputs) >= 6
    # the documented cause shows up where it should, and only there
    assert (inexact > 0) == (not EXACT[name]), f"{inexact} inexact values"


def run_libcosim(system: Path, steps: int):
    """Every connector of `system` after each of `steps` steps under libcosim."""
    ex = CosimExecution.from_ssp_file(str(system), step_size=DT_NS)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    idx = {s.name.decode(): s.index for s in ex.slave_infos()}
    var = {(c, v.name.decode()): v for c, i in idx.items() for v in ex.slave_variables(i)}
    rows = []
    for _ in range(steps):
        ex.step()
        rows.append({f"{c}.{n}": value_of(obs, idx[c], v) for (c, n), v in var.items()})
    return rows, obs, idx, var


def test_the_paper_system_equals_reach_run_jacobi(tmp_path):
    out = tmp_path / "run.csv"
    subprocess.run([str(reach_binary()), "run", str(ROOT / "systems/paper/SystemStructure.ssd"), "--jacobi",
                    "--stop-time", str(STEPS * 0.01), "--output", str(out), "--quiet"], check=True, cwd=ROOT)
    ref = list(csv.DictReader(open(out)))
    cols = [c for c in ref[0] if c != "time"]
    assert len(cols) == 28
    rows, *_ = run_libcosim(ROOT / "systems/paper", STEPS)
    for k in range(STEPS):
        for c in cols:
            assert rows[k][c] == float(ref[k + 1][c]), f"{c} at step {k + 1}"
    # the plant moves (a system that does nothing would match trivially)
    assert len({ref[k]["plant.shoulder"] for k in range(STEPS)}) > 50


def changed_system(tmp_path: Path) -> Path:
    """systems/paper with plant kp = 500 and learner eta = 0.03 in its own files."""
    d = tmp_path / "sys"
    shutil.copytree(ROOT / "systems/paper", d)
    ssd = (d / "SystemStructure.ssd").read_text().replace("../../target/fmu/", str(fmu_path("ArmPlant").parent) + "/")
    (d / "SystemStructure.ssd").write_text(ssd)
    for f, a, b in [("plant.ssv", 'name="kp"><ssv:Real value="800.0"', 'name="kp"><ssv:Real value="500.0"'),
                    ("learner.ssv", 'name="eta"><ssv:Real value="0.06"', 'name="eta"><ssv:Real value="0.03"')]:
        text = (d / f).read_text()
        assert a in text
        (d / f).write_text(text.replace(a, b))
    return d


def test_libcosim_applies_our_parameter_files(tmp_path):
    d = changed_system(tmp_path)
    _, obs, idx, var = run_libcosim(d, 2)
    assert obs.last_real_values(idx["plant"], [var[("plant", "kp")].reference]) == [500.0]
    assert obs.last_real_values(idx["learner"], [var[("learner", "eta")].reference]) == [0.03]
    # and the untouched ones keep the files' values
    assert obs.last_real_values(idx["plant"], [var[("plant", "kd")].reference]) == [40.0]


def test_fmpy_ssp_applies_the_exported_parameter_set(tmp_path, monkeypatch):
    from fmpy.ssp import simulation
    from fmpy.ssp.ssd import read_ssv

    d = changed_system(tmp_path)
    ssp, ssv = tmp_path / "x.ssp", tmp_path / "x.ssv"
    subprocess.run([str(reach_binary()), "export-ssp", str(ssp), "--system", str(d / "SystemStructure.ssd"),
                    "--ssv", str(ssv), "--quiet"], check=True, cwd=ROOT)
    seen = {}
    free = simulation.free_fmu

    def read_then_free(component):
        for n in ("kp", "kd", "eta"):
            if n in component.variables:
                seen[(component.name, n)] = simulation.get_value(component, n)
        free(component)

    monkeypatch.setattr(simulation, "free_fmu", read_then_free)
    simulation.simulate_ssp(str(ssp), stop_time=0.02, step_size=0.01, parameter_set=read_ssv(str(ssv)))
    assert seen == {("plant", "kp"): 500.0, ("plant", "kd"): 40.0, ("learner", "eta"): 0.03}
    # libcosim reads the exported archive's component-level bindings too
    _, obs, idx, var = run_libcosim(ssp, 1)
    assert obs.last_real_values(idx["plant"], [var[("plant", "kp")].reference]) == [500.0]
