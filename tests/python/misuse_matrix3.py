"""The FMI 3.0 misuse matrix of one FMU, run in its own process (a crash is a failure, not a
lost test run): every call of the table below in every state of the FMI 3.0 co-simulation
state machine the FMU can be in, through fmpy's FMU3Slave, printed as JSON
{"call": {"state": status}}; plus the instantiate calls that must return NULL, as
{"instantiate": {"case": true if NULL}}. The FMI 2.0 twin is misuse_matrix.py.

Usage: python misuse_matrix3.py FMU.fmu POISON_JSON
POISON_JSON: parameter values that make fmi3ExitInitializationMode fail (to reach Terminated
through an fmi3Error), e.g. '{"upper_arm_length": -1}'.
"""

import json
import sys
from ctypes import byref, c_int, c_size_t, c_uint32

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import (FMU3Slave, fmi3Boolean, fmi3ClockUpdateCallback, fmi3Float64, fmi3FMUState,
                       fmi3IntermediateUpdateCallback, fmi3LockPreemptionCallback, fmi3LogMessageCallback, fmi3UInt8,
                       fmi3UInt64, fmi3UnlockPreemptionCallback)

# Instantiated, Initialization Mode, Step Mode, Terminated (after fmi3Terminate), and
# Terminated entered through an fmi3Error (a model failure in fmi3ExitInitializationMode)
STATES = ["Instantiated", "InitializationMode", "StepMode", "Terminated", "TerminatedByError"]


def quiet(*_):
    pass


def main():
    path, poison = sys.argv[1], json.loads(sys.argv[2])
    md = read_model_description(path)
    d = extract(path)
    var = {v.name: v for v in md.modelVariables}
    out = next(v for v in md.modelVariables if v.causality == "output" and v.type == "Float64").valueReference
    inp = next(v for v in md.modelVariables if v.causality == "input" and v.type == "Float64")
    par = next(v for v in md.modelVariables if v.causality == "parameter" and v.type == "Float64")
    time = next(v for v in md.modelVariables if v.causality == "independent").valueReference
    boolean = next(v for v in md.modelVariables if v.type == "Boolean").valueReference
    int32 = next((v for v in md.modelVariables if v.type == "Int32"), None)

    def new():
        f = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="m")
        f.instantiate(logMessage=quiet)
        return f

    def reach(state):
        f = new()
        if state == "Instantiated":
            return f
        f.enterInitializationMode(startTime=0.0)
        if state == "InitializationMode":
            return f
        if state == "TerminatedByError":
            for k, v in poison.items():
                f.setFloat64([var[k].valueReference], [float(v)])
            try:
                f.exitInitializationMode()
            except FMICallException:
                return f
            raise SystemExit(f"poison {poison} did not fail initialization")
        f.exitInitializationMode()
        if state == "StepMode":
            return f
        f.doStep(0.0, 0.01)
        f.terminate()
        return f

    vr1 = (c_uint32 * 1)(out)
    f64 = (fmi3Float64 * 4)()
    u64 = (fmi3UInt64 * 4)()
    i32 = (c_int * 4)()
    b = (fmi3Boolean * 6)()
    flags = [fmi3Boolean() for _ in range(5)]
    n = c_size_t()

    def state_round_trip(f, step):
        """GetFMUState, SerializedFMUStateSize, SerializeFMUState, DeserializeFMUState,
        SetFMUState, FreeFMUState: the status of the call `step` (the calls before it OK)."""
        s = fmi3FMUState()
        r = {"get": f.fmi3GetFMUState(f.component, byref(s))}
        size = c_size_t()
        r["size"] = f.fmi3SerializedFMUStateSize(f.component, s, byref(size))
        buf = (fmi3UInt8 * max(size.value, 1))()
        r["serialize"] = f.fmi3SerializeFMUState(f.component, s, buf, size)
        s2 = fmi3FMUState()
        r["deserialize"] = f.fmi3DeserializeFMUState(f.component, buf, size, byref(s2))
        r["set"] = f.fmi3SetFMUState(f.component, s2)
        r["free"] = f.fmi3FreeFMUState(f.component, byref(s))
        f.fmi3FreeFMUState(f.component, byref(s2))
        return r[step]

    calls = {
        "fmi3SetDebugLogging": lambda f: f.fmi3SetDebugLogging(f.component, fmi3Boolean(False), 0, None),
        "fmi3EnterInitializationMode": lambda f: f.enterInitializationMode(startTime=0.0),
        "fmi3ExitInitializationMode": lambda f: f.exitInitializationMode(),
        "fmi3Terminate": lambda f: f.terminate(),
        "fmi3Reset": lambda f: f.reset(),
        "fmi3GetFloat64(output)": lambda f: f.getFloat64([out]),
        "fmi3GetFloat64(time)": lambda f: f.getFloat64([time]),
        "fmi3GetBoolean": lambda f: f.getBoolean([boolean]),
        "fmi3SetFloat64(input)": lambda f: f.setFloat64([inp.valueReference], [float(inp.start)]),
        "fmi3SetFloat64(parameter)": lambda f: f.setFloat64([par.valueReference], [float(par.start)]),
        "fmi3SetFloat64(time)": lambda f: f.setFloat64([time], [0.0]),
        "fmi3GetFloat64(2 values for 1 vr)": lambda f: f.getFloat64([out], 2),
        "fmi3GetFloat32": lambda f: f.getFloat32([out]),
        "fmi3GetInt8": lambda f: f.getInt8([out]),
        "fmi3GetUInt8": lambda f: f.getUInt8([out]),
        "fmi3GetInt16": lambda f: f.getInt16([out]),
        "fmi3GetUInt16": lambda f: f.getUInt16([out]),
        "fmi3GetUInt32": lambda f: f.getUInt32([out]),
        "fmi3GetInt64": lambda f: f.getInt64([out]),
        "fmi3GetUInt64": lambda f: f.getUInt64([out]),
        "fmi3GetString": lambda f: f.getString([out]),
        "fmi3GetBinary": lambda f: f.getBinary([out]),
        "fmi3SetFloat32": lambda f: f.setFloat32([inp.valueReference], [0.0]),
        "fmi3SetInt64": lambda f: f.setInt64([inp.valueReference], [0]),
        "fmi3SetBoolean(Float64 vr)": lambda f: f.setBoolean([inp.valueReference], [True]),
        "fmi3SetString": lambda f: f.setString([inp.valueReference], ["x"]),
        "fmi3SetBinary": lambda f: f.setBinary([inp.valueReference], [b"x"]),
        "fmi3GetClock": lambda f: f.fmi3GetClock(f.component, vr1, 1, b),
        "fmi3SetClock": lambda f: f.fmi3SetClock(f.component, vr1, 1, b),
        "fmi3GetFMUState": lambda f: state_round_trip(f, "get"),
        "fmi3SerializedFMUStateSize": lambda f: state_round_trip(f, "size"),
        "fmi3SerializeFMUState": lambda f: state_round_trip(f, "serialize"),
        "fmi3DeserializeFMUState": lambda f: state_round_trip(f, "deserialize"),
        "fmi3SetFMUState": lambda f: state_round_trip(f, "set"),
        "fmi3FreeFMUState": lambda f: state_round_trip(f, "free"),
        "fmi3DoStep": lambda f: f.doStep(0.0, 0.01),
        "fmi3GetOutputDerivatives(none)": lambda f: f.fmi3GetOutputDerivatives(f.component, vr1, 0, i32, f64, 0),
        "fmi3GetOutputDerivatives(order 1)": lambda f: f.getOutputDerivatives([out], [1]),
        "fmi3EnterEventMode": lambda f: f.fmi3EnterEventMode(f.component),
        "fmi3EnterStepMode": lambda f: f.fmi3EnterStepMode(f.component),
        "fmi3UpdateDiscreteStates": lambda f: f.fmi3UpdateDiscreteStates(
            f.component, *(byref(x) for x in flags), f64),
        "fmi3EvaluateDiscreteStates": lambda f: f.fmi3EvaluateDiscreteStates(f.component),
        "fmi3EnterConfigurationMode": lambda f: f.fmi3EnterConfigurationMode(f.component),
        "fmi3ExitConfigurationMode": lambda f: f.fmi3ExitConfigurationMode(f.component),
        "fmi3GetIntervalDecimal": lambda f: f.fmi3GetIntervalDecimal(f.component, vr1, 1, f64, i32),
        "fmi3GetIntervalFraction": lambda f: f.fmi3GetIntervalFraction(f.component, vr1, 1, u64, u64, i32),
        "fmi3GetShiftDecimal": lambda f: f.fmi3GetShiftDecimal(f.component, vr1, 1, f64),
        "fmi3GetShiftFraction": lambda f: f.fmi3GetShiftFraction(f.component, vr1, 1, u64, u64),
        "fmi3SetIntervalDecimal": lambda f: f.fmi3SetIntervalDecimal(f.component, vr1, 1, f64),
        "fmi3SetIntervalFraction": lambda f: f.fmi3SetIntervalFraction(f.component, vr1, 1, u64, u64),
        "fmi3SetShiftDecimal": lambda f: f.fmi3SetShiftDecimal(f.component, vr1, 1, f64),
        "fmi3SetShiftFraction": lambda f: f.fmi3SetShiftFraction(f.component, vr1, 1, u64, u64),
        "fmi3GetDirectionalDerivative": lambda f: f.fmi3GetDirectionalDerivative(f.component, vr1, 1, vr1, 1, f64, 1, f64, 1),
        "fmi3GetAdjointDerivative": lambda f: f.fmi3GetAdjointDerivative(f.component, vr1, 1, vr1, 1, f64, 1, f64, 1),
        "fmi3GetNumberOfVariableDependencies": lambda f: f.fmi3GetNumberOfVariableDependencies(f.component, out, byref(n)),
        "fmi3GetVariableDependencies": lambda f: f.fmi3GetVariableDependencies(
            f.component, out, (c_size_t * 1)(), (c_uint32 * 1)(), (c_size_t * 1)(), (c_int * 1)(), 1),
        "fmi3EnterContinuousTimeMode": lambda f: f.fmi3EnterContinuousTimeMode(f.component),
        "fmi3CompletedIntegratorStep": lambda f: f.fmi3CompletedIntegratorStep(
            f.component, fmi3Boolean(True), byref(flags[0]), byref(flags[1])),
        "fmi3SetTime": lambda f: f.fmi3SetTime(f.component, 0.0),
        "fmi3SetContinuousStates": lambda f: f.fmi3SetContinuousStates(f.component, f64, 1),
        "fmi3GetContinuousStateDerivatives": lambda f: f.fmi3GetContinuousStateDerivatives(f.component, f64, 1),
        "fmi3GetEventIndicators": lambda f: f.fmi3GetEventIndicators(f.component, f64, 1),
        "fmi3GetContinuousStates": lambda f: f.fmi3GetContinuousStates(f.component, f64, 1),
        "fmi3GetNominalsOfContinuousStates": lambda f: f.fmi3GetNominalsOfContinuousStates(f.component, f64, 1),
        "fmi3GetNumberOfEventIndicators": lambda f: f.fmi3GetNumberOfEventIndicators(f.component, byref(n)),
        "fmi3GetNumberOfContinuousStates": lambda f: f.fmi3GetNumberOfContinuousStates(f.component, byref(n)),
        "fmi3ActivateModelPartition": lambda f: f.fmi3ActivateModelPartition(f.component, out, 0.0),
    }
    if int32 is not None:
        calls["fmi3GetInt32"] = lambda f: f.getInt32([int32.valueReference])
        calls["fmi3SetInt32(parameter)"] = lambda f: f.setInt32([int32.valueReference], [int(int32.start)])
    result = {}
    for name, call in calls.items():
        row = {}
        for state in STATES:
            f = reach(state)
            try:
                r = call(f)
                row[state] = r if isinstance(r, int) else 0
            except FMICallException as e:
                row[state] = e.status
            f.freeInstance()
        result[name] = row

    # Instantiation: the other interface types, event mode, intermediate variables and a
    # wrong token are refused (NULL), with a message.
    probe = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="p")
    log = fmi3LogMessageCallback(quiet)
    update = fmi3IntermediateUpdateCallback()
    name, token = b"p", md.guid.encode()
    cases = {
        "ModelExchange": lambda: probe.fmi3InstantiateModelExchange(name, token, None, False, False, None, log),
        "ScheduledExecution": lambda: probe.fmi3InstantiateScheduledExecution(
            name, token, None, False, False, None, log, fmi3ClockUpdateCallback(), fmi3LockPreemptionCallback(),
            fmi3UnlockPreemptionCallback()),
        "CoSimulation(eventModeUsed)": lambda: probe.fmi3InstantiateCoSimulation(
            name, token, None, False, False, True, False, (c_uint32 * 0)(), 0, None, log, update),
        "CoSimulation(requiredIntermediateVariables)": lambda: probe.fmi3InstantiateCoSimulation(
            name, token, None, False, False, False, False, (c_uint32 * 1)(out), 1, None, log, update),
        "CoSimulation(wrong token)": lambda: probe.fmi3InstantiateCoSimulation(
            name, b"{00000000-0000-0000-0000-000000000000}", None, False, False, False, False, (c_uint32 * 0)(), 0, None, log, update),
        "CoSimulation(blank name)": lambda: probe.fmi3InstantiateCoSimulation(
            b" ", token, None, False, False, False, False, (c_uint32 * 0)(), 0, None, log, update),
        "CoSimulation(valid)": lambda: probe.fmi3InstantiateCoSimulation(
            name, token, None, False, False, False, True, (c_uint32 * 0)(), 0, None, log, update),
    }
    inst = {}
    for case, call in cases.items():
        c = call()
        inst[case] = not c
        if c:
            probe.fmi3FreeInstance(c)
    probe.freeLibrary()
    result["instantiate"] = inst
    print(json.dumps(result))


if __name__ == "__main__":
    main()
