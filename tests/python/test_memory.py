"""Memory: N instantiate/initialize/step/state/free cycles of each shipped FMU's binary under
valgrind memcheck, from a C host, with no definite leaks and no invalid accesses, through the
FMI 2.0 functions (tests/c/lifecycle.c) and through the FMI 3.0 functions of the FMI 3.0 FMU
(tests/c/lifecycle3.c, which also calls refused functions and instantiations).
N is 1000 (the issue's count; a few minutes under valgrind for the six runs; REACH_LEAK_CYCLES=N
for a quicker look); skipped with a message if valgrind or gcc is missing, a failure naming the
missing tool in strict mode (CI, REACH_STRICT_TESTS=1; .ci/run installs valgrind)."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from fmpy import extract, read_model_description

from conftest import fmu_path, need_tool

HERE = Path(__file__).resolve().parent
CYCLES = int(os.environ.get("REACH_LEAK_CYCLES", "1000"))


@pytest.fixture(scope="module")
def hosts(tmp_path_factory):
    need_tool("valgrind", shutil.which("valgrind") is not None, "apt-get install valgrind")
    need_tool("gcc", shutil.which("gcc") is not None, "apt-get install gcc")
    exes = {}
    for version, source in [(2, "lifecycle.c"), (3, "lifecycle3.c")]:
        exe = tmp_path_factory.mktemp("c") / source[:-2]
        subprocess.run(["gcc", "-O1", "-g", "-Wall", "-o", str(exe), str(HERE.parent / "c" / source), "-ldl"], check=True)
        exes[version] = exe
    return exes


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name,steps", [("ArmPlant", 10), ("ReachLearner", 10), ("ArmPlantAnalytic", 10)])
def test_no_leaks_under_valgrind(hosts, name, steps, version):
    path = fmu_path(name, version)
    md = read_model_description(str(path))
    d = extract(str(path))
    lib = Path(d) / "binaries" / ("linux64" if version == 2 else "x86_64-linux") / f"{name}.so"
    host = hosts[version]
    p = subprocess.run(
        ["valgrind", "--leak-check=full", "--errors-for-leak-kinds=definite", "--error-exitcode=9",
         "--quiet", str(host), str(lib), md.guid, str(CYCLES), str(steps)],
        capture_output=True, text=True, timeout=3000)
    shutil.rmtree(d, ignore_errors=True)
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stderr[-4000:]}"
    assert f"ok {CYCLES} cycles" in p.stdout
