"""The FMI misuse matrix of one FMU, run in its own process (so a crash is a failure, not a
lost test run): every call of the table below in every state, printed as JSON
{"function": {"state": status}}.

Usage: python misuse_matrix.py FMU.fmu POISON_JSON
POISON_JSON: parameter values that make fmi2ExitInitializationMode fail (to reach the
error state), e.g. '{"upper_arm_length": -1}'.
"""

import json
import sys
from ctypes import byref, c_double, c_int

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2FMUstate

STATES = ["instantiated", "initializationMode", "stepComplete", "terminated", "error"]


def main():
    path, poison = sys.argv[1], json.loads(sys.argv[2])
    md = read_model_description(path)
    d = extract(path)
    var = {v.name: v for v in md.modelVariables}
    out = next(v for v in md.modelVariables if v.causality == "output" and v.type == "Real")
    inp = next(v for v in md.modelVariables if v.causality == "input" and v.type == "Real")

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
    }
    result = {}
    for name, call in calls.items():
        row = {}
        for state in STATES:
            f = reach(state)
            try:
                r = call(f)
                row[state] = r if isinstance(r, int) and name in ("fmi2CancelStep", "fmi2GetRealStatus") else 0
            except FMICallException as e:
                row[state] = e.status
            f.freeInstance()
        result[name] = row
    print(json.dumps(result))


if __name__ == "__main__":
    main()
