"""`reach` imports FMI 3.0 co-simulation FMUs: `reach simulate` of each shipped FMI 3.0 FMU
equals `fmpy simulate` of it (fmpy's FMU3Slave) and `reach simulate` of its FMI 2.0 twin,
bit for bit; an FMI 3.0 FMU of another tool (pythonfmu3, examples/python-fmi3/Gain3.py) equals
fmpy too; and an FMU that ends the simulation (the test FMU Countdown, both versions) ends
`reach simulate` as it ends `fmpy simulate`: the same rows up to the time it reached, exit 0,
a note naming the FMU and the time."""

import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import FMU_DIR, ROOT, SHIPPED, fmu_path
from test_crossval_master import reach_binary

INPUT = ROOT / "fmus" / "arm-plant" / "reference" / "ArmPlant_in.csv"
LEARNER_INPUT = ROOT / "fmus" / "reach-learner" / "reference" / "ReachLearner_in.csv"


def fmi3(name: str) -> Path:
    p = FMU_DIR / "fmi3" / f"{name}.fmu"
    if not p.exists():
        pytest.fail(f"{p} is missing: `cargo fmu` writes the FMI 3.0 FMUs (scripts/test.sh runs it)")
    return p


def countdown(version: int) -> Path:
    p = FMU_DIR / "test" / ("fmi3" if version == 3 else "") / "Countdown.fmu"
    if not p.exists():
        pytest.fail(f"{p} is missing: `cargo fmu` writes the test FMUs to target/fmu/test/")
    return p


def reach_simulate(fmu: Path, out: Path, stop: float, inp: Path = None, start=(), env=None):
    cmd = [str(reach_binary()), "simulate", str(fmu), "--output", str(out), "--stop-time", str(stop)]
    if inp is not None:
        cmd += ["--input", str(inp)]
    for k, v in start:
        cmd += ["--start", f"{k}={v}"]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env=env)


def fmpy_simulate(fmu: Path, out: Path, stop: float, inp: Path = None, start=()):
    cmd = [str(Path(sys.executable).parent / "fmpy"), "simulate", str(fmu), "--output-file", str(out),
           "--stop-time", str(stop), "--output-interval", "0.01"]
    if inp is not None:
        cmd += ["--input-file", str(inp)]
    if start:
        cmd += ["--start-values"] + [str(x) for kv in start for x in kv]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p


def rows(path: Path):
    """The header and the values (fmpy writes FMI 3.0 Booleans as True/False and numbers in
    Python's spelling: compared as numbers, exactly)."""
    r = list(csv.reader(open(path)))
    num = lambda x: 1.0 if x == "True" else 0.0 if x == "False" else float(x)
    return [r[0]] + [[num(x) for x in row] for row in r[1:]]


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_fmi3_fmus_equal_fmpy_and_their_fmi2_twins(name, tmp_path):
    inp = LEARNER_INPUT if name == "ReachLearner" else INPUT
    p = reach_simulate(fmi3(name), tmp_path / "r3.csv", 2.0, inp)
    assert p.returncode == 0, p.stderr
    fmpy_simulate(fmi3(name), tmp_path / "f3.csv", 2.0, inp)
    ours, theirs = rows(tmp_path / "r3.csv"), rows(tmp_path / "f3.csv")
    assert len(ours) == 202 and ours == theirs
    p = reach_simulate(fmu_path(name), tmp_path / "r2.csv", 2.0, inp)
    assert p.returncode == 0, p.stderr
    assert rows(tmp_path / "r2.csv") == ours


def test_an_fmi3_fmu_of_another_tool_equals_fmpy(tmp_path):
    builder = Path(sys.executable).parent / "pythonfmu3"
    if not builder.exists():
        pytest.fail(f"{builder} is missing: install tests/python/requirements.lock (scripts/setup-python.sh)")
    shutil.copy(ROOT / "examples" / "python-fmi3" / "Gain3.py", tmp_path)
    subprocess.run([str(builder), "build", "-f", "Gain3.py", "-d", str(tmp_path)], cwd=tmp_path, check=True,
                   capture_output=True)
    fmu = tmp_path / "Gain3.fmu"
    inp = tmp_path / "in.csv"
    inp.write_text('"time","u"\n0.0,1.0\n0.5,1.0\n0.5,3.0\n1.0,3.0\n')
    env = dict(os.environ, REACH_PYTHON=sys.executable)  # the pythonfmu3 binary needs libpython
    p = reach_simulate(fmu, tmp_path / "r.csv", 1.0, inp, start=[("k", 1.5)], env=env)
    assert p.returncode == 0, p.stderr
    fmpy_simulate(fmu, tmp_path / "f.csv", 1.0, inp, start=[("k", 1.5)])
    ours = rows(tmp_path / "r.csv")
    assert ours == rows(tmp_path / "f.csv")
    # the step in u at t = 0.5 reached y = k u (1.5 before, 4.5 after)
    assert {r[1] for r in ours[2:]} == {1.5, 4.5}


@pytest.mark.parametrize("version", [2, 3])
def test_an_fmu_that_ends_the_simulation_ends_it_as_in_fmpy(version, tmp_path):
    fmu = countdown(version)
    p = reach_simulate(fmu, tmp_path / "r.csv", 1.0, start=[("end_time", 0.305)])
    assert p.returncode == 0, p.stderr
    assert "ended the simulation at t = 0.31 s" in p.stderr and "Countdown.fmu" in p.stderr, p.stderr
    fmpy_simulate(fmu, tmp_path / "f.csv", 1.0, start=[("end_time", 0.305)])
    ours = rows(tmp_path / "r.csv")
    assert ours == rows(tmp_path / "f.csv")
    assert ours[-1][0] == 0.31 and len(ours) == 33
    # without the end inside the run, all 101 rows
    p = reach_simulate(fmu, tmp_path / "all.csv", 1.0, start=[("end_time", 5.0)])
    assert p.returncode == 0 and "ended" not in p.stderr and len(rows(tmp_path / "all.csv")) == 102
