"""Memory: N instantiate/initialize/step/state/free cycles of each shipped FMU's binary under
valgrind memcheck, from a C host, with no definite leaks and no invalid accesses.
N is 1000 (the issue's count; about 4 minutes under valgrind for the three FMUs; REACH_LEAK_CYCLES=N for a quicker look); skipped with a message if valgrind
or gcc is missing (.ci/run installs valgrind)."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from fmpy import extract, read_model_description

from conftest import fmu_path

HERE = Path(__file__).resolve().parent
CYCLES = int(os.environ.get("REACH_LEAK_CYCLES", "1000"))


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    if not shutil.which("valgrind") or not shutil.which("gcc"):
        pytest.skip("valgrind or gcc not installed")
    exe = tmp_path_factory.mktemp("c") / "lifecycle"
    subprocess.run(["gcc", "-O1", "-g", "-o", str(exe), str(HERE.parent / "c" / "lifecycle.c"), "-ldl"], check=True)
    return exe


@pytest.mark.parametrize("name,steps", [("ArmPlant", 10), ("ReachLearner", 10), ("ArmPlantAnalytic", 10)])
def test_no_leaks_under_valgrind(host, name, steps):
    md = read_model_description(str(fmu_path(name)))
    d = extract(str(fmu_path(name)))
    lib = Path(d) / "binaries" / "linux64" / f"{name}.so"
    p = subprocess.run(
        ["valgrind", "--leak-check=full", "--errors-for-leak-kinds=definite", "--error-exitcode=9",
         "--quiet", str(host), str(lib), md.guid, str(CYCLES), str(steps)],
        capture_output=True, text=True, timeout=3000)
    shutil.rmtree(d, ignore_errors=True)
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stderr[-4000:]}"
    assert f"ok {CYCLES} cycles" in p.stdout
