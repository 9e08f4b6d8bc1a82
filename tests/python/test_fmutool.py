"""fmu-manipulation-toolbox (`fmutool -input X.fmu -check`, pinned in requirements.lock): the
FMI 2.0 schema and semantic checks find no error in any shipped FMU. fmutool exits 0 even
when it finds errors, so its ERROR lines are what counts; a doctored FMU shows that they are
found."""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from conftest import SHIPPED, fmu_path

FMUTOOL = Path(sys.executable).parent / "fmutool"


def check(fmu: Path) -> list:
    """fmutool's ERROR lines for `fmu` (its exit code is not reliable: 0 for semantic
    errors, non-zero for schema errors)."""
    if not FMUTOOL.exists():
        pytest.fail(f"{FMUTOOL} is missing: install tests/python/requirements.lock (scripts/setup-python.sh)")
    p = subprocess.run([str(FMUTOOL), "-input", str(fmu), "-check"], capture_output=True, text=True)
    out = p.stdout + p.stderr
    assert "FMU Semantic Checks" in out, out
    errors = [l for l in out.splitlines() if l.startswith("ERROR")]
    assert p.returncode == 0 or errors, out
    return errors


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_fmus_pass_fmutool(name):
    assert check(fmu_path(name)) == []


def test_fmutool_finds_a_doctored_fmu(tmp_path):
    bad = tmp_path / "Bad.fmu"
    with zipfile.ZipFile(fmu_path("ArmPlant")) as zin, zipfile.ZipFile(bad, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'causality="output"', b'causality="outptu"', 1)
            zout.writestr(item, data)
    assert check(bad), "fmutool found nothing wrong with an invalid causality"
