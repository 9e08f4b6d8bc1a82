"""The FMI misuse matrix of one FMU, run in its own process (so a crash is a failure, not a
lost test run): every call of the table below in every state, printed as JSON
{"function": {"state": status}}.

Usage: python misuse_matrix.py FMU.fmu POISON_JSON
POISON_JSON: parameter values that make fmi2ExitInitializationMode fail (to reach the
error state), e.g. '{"upper_arm_length": -1}'.
"""

import json
import sys
from ctypes import byref, c_double, c_int, c_size_t

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Boolean, fmi2FMUstate, fmi2Integer, fmi2Real, fmi2String, fmi2ValueReference

STATES = ["instantiated", "initializationMode", "stepComplete", "terminated", "error"]


def main():
    path, poison = sys.argv[1], json.loads(sys.argv[2])
    md = read_model_description(path)
    d = extract(path)
    var = {v.name: v for v in md.modelVariables}
    out = next(v for v in md.modelVariables if v.causality == "output" and v.type == "Real")
    inp = next(v for v in md.modelVariables if v.causality == "input" and v.type == "Real")
    param = next(v for v in md.modelVariables if v.causality == "parameter" and v.type == "Real")

    def new():
        f = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="m")
        f.instantiate()
        return f

    def reach(state):
        f = new()
        if state == "instantiated":
            return f
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        if state == "initializationMode":
            return f
        if state == "error":
            for k, v in poison.items():
                f.setReal([var[k].valueReference], [float(v)])
            try:
                f.exitInitializationMode()
            except FMICallException:
                return f
            raise SystemExit(f"poison {poison} did not fail initialization")
        f.exitInitializationMode()
        if state == "stepComplete":
            return f
        f.doStep(0.0, 0.01)
        f.terminate()
        return f

    def get_real_status(f):
        v = c_double()
        return f.fmi2GetRealStatus(f.component, 2, byref(v))  # fmi2LastSuccessfulTime

    def status_call(fname, kind, ctype):
        def call(f):
            v = ctype()
            return getattr(f, fname)(f.component, kind, byref(v))
        return call

    def state_then(op):
        """Takes an FMU state, applies `op(f, state)` (whose status is recorded), frees it."""
        def call(f):
            s = f.getFMUState()
            try:
                return op(f, s)
            finally:
                if op is not free_state:
                    f.freeFMUState(s)
        return call

    def free_state(f, s):
        f.freeFMUState(s)

    def deserialize(f, s):
        f.freeFMUState(f.deSerializeFMUstate(f.serializeFMUState(s)))

    def serialized_size(f, s):
        n = c_size_t()
        f.fmi2SerializedFMUstateSize(f.component, s, byref(n))

    ints = [v for v in md.modelVariables if v.type == "Integer"]
    int_param = next((v for v in ints if v.causality == "parameter"), None)
    bools = [v for v in md.modelVariables if v.type == "Boolean"]
    vr1 = (fmi2ValueReference * 1)(out.valueReference)
    order1 = (fmi2Integer * 1)(1)
    val1 = (fmi2Real * 1)(0.0)

    calls = {
        "fmi2SetDebugLogging": lambda f: f.setDebugLogging(False, []),
        "fmi2SetupExperiment": lambda f: f.setupExperiment(startTime=0.0),
        "fmi2EnterInitializationMode": lambda f: f.enterInitializationMode(),
        "fmi2ExitInitializationMode": lambda f: f.exitInitializationMode(),
        "fmi2Terminate": lambda f: f.terminate(),
        "fmi2Reset": lambda f: f.reset(),
        "fmi2GetReal": lambda f: f.getReal([out.valueReference]),
        "fmi2SetReal(input)": lambda f: f.setReal([inp.valueReference], [float(inp.start)]),
        "fmi2GetFMUstate": lambda f: f.getFMUState(),
        "fmi2DoStep": lambda f: f.doStep(0.0, 0.01),
        "fmi2CancelStep": lambda f: f.fmi2CancelStep(f.component),
        "fmi2GetRealStatus": get_real_status,
        # the other value types (no String variables: the empty call)
        "fmi2GetBoolean": lambda f: f.getBoolean([bools[0].valueReference]),
        "fmi2GetString(none)": lambda f: f.getString([]),
        "fmi2SetBoolean(none)": lambda f: f.setBoolean([], []),
        "fmi2SetString(none)": lambda f: f.setString([], []),
        "fmi2SetReal(parameter)": lambda f: f.setReal([param.valueReference], [float(param.start)]),
        # FMU state
        "fmi2SetFMUstate": state_then(lambda f, s: f.setFMUState(s)),
        "fmi2FreeFMUstate": state_then(free_state),
        "fmi2SerializedFMUstateSize": state_then(serialized_size),
        "fmi2SerializeFMUstate": state_then(lambda f, s: f.serializeFMUState(s)),
        "fmi2DeSerializeFMUstate": state_then(deserialize),
        # derivatives: none provided; only the empty calls of the interpolation functions
        "fmi2GetDirectionalDerivative": lambda f: f.getDirectionalDerivative([out.valueReference], [inp.valueReference], [1.0]),
        "fmi2SetRealInputDerivatives(none)": lambda f: f.fmi2SetRealInputDerivatives(f.component, vr1, 0, order1, val1),
        "fmi2SetRealInputDerivatives(order 1)": lambda f: f.fmi2SetRealInputDerivatives(f.component, vr1, 1, order1, val1),
        "fmi2GetRealOutputDerivatives(none)": lambda f: f.fmi2GetRealOutputDerivatives(f.component, vr1, 0, order1, val1),
        "fmi2GetRealOutputDerivatives(order 1)": lambda f: f.fmi2GetRealOutputDerivatives(f.component, vr1, 1, order1, val1),
        # the status family: fmi2Terminated (Boolean) is known, the other kinds are fmi2Discard
        "fmi2GetBooleanStatus(terminated)": status_call("fmi2GetBooleanStatus", 3, fmi2Boolean),
        "fmi2GetStatus(doStepStatus)": status_call("fmi2GetStatus", 0, c_int),
        "fmi2GetIntegerStatus(lastSuccessfulTime)": status_call("fmi2GetIntegerStatus", 2, fmi2Integer),
        "fmi2GetStringStatus(pendingStatus)": status_call("fmi2GetStringStatus", 1, fmi2String),
    }
    if ints:
        calls["fmi2GetInteger"] = lambda f: f.getInteger([ints[0].valueReference])
    if int_param is not None:
        calls["fmi2SetInteger(parameter)"] = lambda f: f.setInteger([int_param.valueReference], [int(int_param.start)])
    raw = {n for n in calls if n == "fmi2CancelStep" or "Status" in n}
    result = {}
    for name, call in calls.items():
        row = {}
        for state in STATES:
            f = reach(state)
            try:
                r = call(f)
                row[state] = r if isinstance(r, int) and name in raw else 0
            except FMICallException as e:
                row[state] = e.status
            f.freeInstance()
        result[name] = row
    print(json.dumps(result))


if __name__ == "__main__":
    main()
