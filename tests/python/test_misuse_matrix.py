"""FMI misuse matrix for every shipped FMU, each in a subprocess (a crash fails the test).

Expected statuses follow the FMI 2.0 co-simulation state table (standard section 4.2.4,
"State Machine of Calling Sequence from Master to Slave"): a call marked allowed in a state
returns fmi2OK, every other call fmi2Error (3). Our FMUs never enter stepInProgress, so
fmi2CancelStep is never allowed. fmi2GetRealStatus is allowed in stepComplete and
terminated (stepFailed/stepCanceled never occur)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import fmu_path

OK, ERR = 0, 3
I, IM, SC, T, E = "instantiated", "initializationMode", "stepComplete", "terminated", "error"
ALLOWED = {
    "fmi2SetDebugLogging": {I, IM, SC, T, E},
    "fmi2SetupExperiment": {I},
    "fmi2EnterInitializationMode": {I},
    "fmi2ExitInitializationMode": {IM},
    "fmi2Terminate": {SC},
    "fmi2Reset": {I, IM, SC, T, E},
    "fmi2GetReal": {IM, SC, T, E},
    "fmi2SetReal(input)": {I, IM, SC},
    "fmi2GetFMUstate": {I, IM, SC, T, E},
    "fmi2DoStep": {SC},
    "fmi2CancelStep": set(),
    "fmi2GetRealStatus": {SC, T},
}
POISON = {
    "ArmPlant": {"upper_arm_length": -1.0},
    "ReachLearner": {"shoulder_min": 2.0, "shoulder_max": 1.0},
    "ArmPlantAnalytic": {"upper_arm_length": -1.0},
}


@pytest.mark.parametrize("name", sorted(POISON))
def test_misuse_matrix(name):
    script = Path(__file__).with_name("misuse_matrix.py")
    p = subprocess.run([sys.executable, str(script), str(fmu_path(name)), json.dumps(POISON[name])],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"matrix process failed (exit {p.returncode}):\n{p.stderr[-2000:]}"
    got = json.loads(p.stdout.strip().splitlines()[-1])
    wrong = []
    for func, allowed in ALLOWED.items():
        for state, status in got[func].items():
            want = OK if state in allowed else ERR
            if status != want:
                wrong.append(f"{func} in {state}: got {status}, want {want}")
    assert not wrong, "\n".join(wrong)
