"""FMI misuse matrix for every shipped FMU, FMI 2.0 (misuse_matrix.py) and FMI 3.0
(misuse_matrix3.py, table ALLOWED3 below), each in a subprocess (a crash fails the test).

Expected statuses follow the FMI 2.0 co-simulation state table (standard section 4.2.4,
"State Machine of Calling Sequence from Master to Slave"): a call marked allowed in a state
returns fmi2OK, every other call fmi2Error (3). Our FMUs never enter stepInProgress, so
fmi2CancelStep is never allowed. The fmi2Get*Status calls are allowed in stepComplete and
terminated (stepFailed/stepCanceled never occur); of their kinds only fmi2LastSuccessfulTime
(Real) and fmi2Terminated (Boolean) are known, the others return fmi2Discard (2), as the
standard prescribes for unavailable information. Every fmi2 function is in the table: the
get/set calls of each type (String and, without variables, Boolean sets as the empty call),
the six FMU-state calls, and the derivative calls, which the FMUs do not provide
(providesDirectionalDerivative, canInterpolateInputs false; maxOutputDerivativeOrder 0):
only the empty interpolation calls succeed. Rows for Integer variables exist only for FMUs
that have one (ArmPlantAnalytic has none)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import fmu_path

OK, DISCARD, ERR = 0, 2, 3
I, IM, SC, T, E = "instantiated", "initializationMode", "stepComplete", "terminated", "error"
ANY = {I, IM, SC, T, E}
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
    "fmi2GetInteger": {IM, SC, T, E},
    "fmi2GetBoolean": {IM, SC, T, E},
    "fmi2GetString(none)": {IM, SC, T, E},
    "fmi2SetInteger(parameter)": {I, IM},
    "fmi2SetReal(parameter)": {I, IM},
    "fmi2SetBoolean(none)": {I, IM, SC},
    "fmi2SetString(none)": {I, IM, SC},
    **{f: ANY for f in ["fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
                        "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate"]},
    "fmi2GetDirectionalDerivative": set(),
    "fmi2SetRealInputDerivatives(none)": {I, IM, SC},
    "fmi2SetRealInputDerivatives(order 1)": set(),
    "fmi2GetRealOutputDerivatives(none)": {SC, T, E},
    "fmi2GetRealOutputDerivatives(order 1)": set(),
    "fmi2GetBooleanStatus(terminated)": {SC, T},
    "fmi2GetStatus(doStepStatus)": {SC, T},
    "fmi2GetIntegerStatus(lastSuccessfulTime)": {SC, T},
    "fmi2GetStringStatus(pendingStatus)": {SC, T},
}
# The status an allowed call returns, where it is not fmi2OK.
WHEN_ALLOWED = {f: DISCARD for f in ["fmi2GetStatus(doStepStatus)", "fmi2GetIntegerStatus(lastSuccessfulTime)",
                                     "fmi2GetStringStatus(pendingStatus)"]}
INTEGER_ROWS = {"fmi2GetInteger", "fmi2SetInteger(parameter)"}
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
    expected = {f for f in ALLOWED if f not in INTEGER_ROWS or f in got}
    assert set(got) == expected, "the matrix and the table name the same calls"
    if name != "ArmPlantAnalytic":
        assert INTEGER_ROWS <= set(got), "an FMU with Integer parameters has the Integer rows"
    wrong = []
    for func, allowed in ALLOWED.items():
        for state, status in got.get(func, {}).items():
            want = WHEN_ALLOWED.get(func, OK) if state in allowed else ERR
            if status != want:
                wrong.append(f"{func} in {state}: got {status}, want {want}")
    assert not wrong, "\n".join(wrong)
    assert all(len(row) == 5 for row in got.values()), "every call in each of the five states"


# FMI 3.0 (standard 3.0.2 sections 3.2 "common states" and 4.2 "co-simulation state machine"):
# the calls each state lists as allowed return fmi3OK, every other call fmi3Error. The FMU has no
# event mode, clocks, configuration mode, intermediate update or model exchange, so the calls of
# those states are allowed in none. "TerminatedByError" is Terminated entered through an fmi3Error
# (a model failure in fmi3ExitInitializationMode): the same calls as Terminated.
I3, IM3, SM3, T3, E3 = "Instantiated", "InitializationMode", "StepMode", "Terminated", "TerminatedByError"
ANY3 = {I3, IM3, SM3, T3, E3}
ALLOWED3 = {
    "fmi3SetDebugLogging": ANY3,
    "fmi3EnterInitializationMode": {I3},
    "fmi3ExitInitializationMode": {IM3},
    "fmi3Terminate": {SM3},  # the Initialized super state
    "fmi3Reset": ANY3,
    # getters everywhere (Instantiated: start values; Terminated: for debugging)
    "fmi3GetFloat64(output)": ANY3,
    "fmi3GetFloat64(time)": ANY3,
    "fmi3GetBoolean": ANY3,
    "fmi3GetInt32": ANY3,
    # inputs in Instantiated, Initialization Mode and Step Mode; fixed parameters before Step Mode
    "fmi3SetFloat64(input)": {I3, IM3, SM3},
    "fmi3SetFloat64(parameter)": {I3, IM3},
    "fmi3SetInt32(parameter)": {I3, IM3},
    "fmi3SetFloat64(time)": set(),  # the independent variable is never set
    # scalars only, and no variables of the other types
    "fmi3GetFloat64(2 values for 1 vr)": set(),
    **{f: set() for f in ["fmi3GetFloat32", "fmi3GetInt8", "fmi3GetUInt8", "fmi3GetInt16", "fmi3GetUInt16",
                          "fmi3GetUInt32", "fmi3GetInt64", "fmi3GetUInt64", "fmi3GetString", "fmi3GetBinary",
                          "fmi3SetFloat32", "fmi3SetInt64", "fmi3SetBoolean(Float64 vr)", "fmi3SetString",
                          "fmi3SetBinary"]},
    # FMU state: the FMUStateSettable super state, i.e. every state
    **{f: ANY3 for f in ["fmi3GetFMUState", "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState",
                         "fmi3DeserializeFMUState", "fmi3SetFMUState", "fmi3FreeFMUState"]},
    "fmi3DoStep": {SM3},
    # maxOutputDerivativeOrder = 0: only the empty call, in Step Mode and Terminated
    "fmi3GetOutputDerivatives(none)": {SM3, T3, E3},
    "fmi3GetOutputDerivatives(order 1)": set(),
    # not provided: event mode, clocks, configuration mode, derivatives, dependencies,
    # model exchange, scheduled execution
    **{f: set() for f in [
        "fmi3EnterEventMode", "fmi3EnterStepMode", "fmi3UpdateDiscreteStates", "fmi3EvaluateDiscreteStates",
        "fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode", "fmi3GetClock", "fmi3SetClock",
        "fmi3GetIntervalDecimal", "fmi3GetIntervalFraction", "fmi3GetShiftDecimal", "fmi3GetShiftFraction",
        "fmi3SetIntervalDecimal", "fmi3SetIntervalFraction", "fmi3SetShiftDecimal", "fmi3SetShiftFraction",
        "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative", "fmi3GetNumberOfVariableDependencies",
        "fmi3GetVariableDependencies", "fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep",
        "fmi3SetTime", "fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators",
        "fmi3GetContinuousStates", "fmi3GetNominalsOfContinuousStates", "fmi3GetNumberOfEventIndicators",
        "fmi3GetNumberOfContinuousStates", "fmi3ActivateModelPartition"]},
}
# instantiate calls that must return NULL (True) or an instance (False)
INSTANTIATE3 = {"ModelExchange": True, "ScheduledExecution": True, "CoSimulation(eventModeUsed)": True,
                "CoSimulation(requiredIntermediateVariables)": True, "CoSimulation(wrong token)": True,
                "CoSimulation(blank name)": True, "CoSimulation(valid)": False}


@pytest.mark.parametrize("name", sorted(POISON))
def test_misuse_matrix_fmi3(name):
    script = Path(__file__).with_name("misuse_matrix3.py")
    p = subprocess.run([sys.executable, str(script), str(fmu_path(name, 3)), json.dumps(POISON[name])],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"matrix process failed (exit {p.returncode}):\n{p.stderr[-2000:]}"
    got = json.loads(p.stdout.strip().splitlines()[-1])
    assert got.pop("instantiate") == INSTANTIATE3
    int32_rows = {"fmi3GetInt32", "fmi3SetInt32(parameter)"}
    expected = {f for f in ALLOWED3 if f not in int32_rows or f in got}
    assert set(got) == expected, "the matrix and the table name the same calls"
    wrong = []
    for func, allowed in ALLOWED3.items():
        for state, status in got.get(func, {}).items():
            want = OK if state in allowed else ERR
            if status != want:
                wrong.append(f"{func} in {state}: got {status}, want {want}")
    assert not wrong, "\n".join(wrong)
    assert len(got) * 5 >= 300, "every call in each of the five states"
