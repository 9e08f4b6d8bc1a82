"""The FMI 3.0 FMUs (target/fmu/fmi3) through fmpy's FMI 3.0 importer, against their FMI 2.0
twins: fmpy validate, modelDescription 3.0 vs 2.0, `fmpy simulate` on the reference inputs bit
for bit equal to the FMI 2.0 twin, FMU state get/set and serialize round trips (also with bytes
serialized by the FMI 2.0 twin), bad arguments, wrong instantiation token. The misuse matrix
is in test_misuse_matrix.py, the memory check in test_memory.py."""

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.util import read_csv
from fmpy.validation import validate_fmu

from conftest import ROOT, SHIPPED, Driver, Driver3, fmu3_path, fmu_path

PLANT_IN = ROOT / "fmus" / "arm-plant" / "reference" / "ArmPlant_in.csv"
LEARNER_IN = ROOT / "fmus" / "reach-learner" / "reference" / "ReachLearner_in.csv"
# (reference input, stop time) per FMU
REFERENCE = {"ArmPlant": (PLANT_IN, 4.0), "ArmPlantAnalytic": (PLANT_IN, 4.0), "ReachLearner": (LEARNER_IN, 3.0)}
TYPE_3_OF_2 = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}


@pytest.mark.parametrize("name", SHIPPED)
def test_fmpy_validate_reports_no_problems(name):
    path = fmu3_path(name)
    assert read_model_description(str(path)).fmiVersion == "3.0"
    problems = validate_fmu(str(path))
    assert problems == [], problems


@pytest.mark.parametrize("name", SHIPPED)
def test_model_description_is_the_fmi2_table(name):
    md2 = read_model_description(str(fmu_path(name)))
    md3 = read_model_description(str(fmu3_path(name)))
    assert md3.guid == md2.guid, "instantiationToken is the FMI 2.0 GUID"
    assert md3.modelExchange is None and md3.coSimulation is not None
    cs = md3.coSimulation
    assert cs.modelIdentifier == name
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.canHandleVariableCommunicationStepSize
    assert not (cs.hasEventMode or cs.mightReturnEarlyFromDoStep or cs.providesIntermediateUpdate
                or cs.canBeInstantiatedOnlyOncePerProcess or cs.providesAdjointDerivatives
                or cs.providesEvaluateDiscreteStates)
    assert cs.maxOutputDerivativeOrder == 0
    v2 = {v.name: v for v in md2.modelVariables}
    v3 = {v.name: v for v in md3.modelVariables}
    assert set(v3) == set(v2) | {"time"}
    t = v3["time"]
    assert (t.causality, t.variability, t.type, t.unit) == ("independent", "continuous", "Float64", "s")
    assert t.valueReference == len(md2.modelVariables), "time comes after the table"
    for n, a in v2.items():
        b = v3[n]
        assert (b.valueReference, b.causality, b.variability, b.type, b.unit, b.displayUnit, b.start) == \
            (a.valueReference, a.causality, a.variability, TYPE_3_OF_2[a.type], a.unit, a.displayUnit, a.start), n
    assert [u.variable.name for u in md3.outputs] == [u.variable.name for u in md2.outputs]
    assert [u.variable.name for u in md3.initialUnknowns] == [u.variable.name for u in md2.initialUnknowns]
    units3 = {u.name: [(d.name, d.factor) for d in u.displayUnits] for u in md3.unitDefinitions}
    units2 = {u.name: [(d.name, d.factor) for d in u.displayUnits] for u in md2.unitDefinitions}
    assert units3 == {**units2, "s": []} or units3 == units2, (units3, units2)
    assert [(c.name, c.description) for c in md3.logCategories] == [(c.name, c.description) for c in md2.logCategories]
    assert [c.name for c in md3.logCategories] == ["logStatusError", "logStatusWarning", "logCalls", "logEvents"]


def simulate(path, inp, stop):
    return simulate_fmu(str(path), start_time=0.0, stop_time=stop, output_interval=0.01, input=inp)


@pytest.mark.parametrize("name", SHIPPED)
def test_simulate_equals_the_fmi2_twin_bit_for_bit(name):
    csv, stop = REFERENCE[name]
    inp = read_csv(str(csv))
    a = simulate(fmu_path(name), inp, stop)
    b = simulate(fmu3_path(name), inp, stop)
    assert a.dtype.names == b.dtype.names
    assert len(a) == len(b) == int(round(stop / 0.01)) + 1
    for n in a.dtype.names:
        assert a[n].dtype == b[n].dtype and a[n].tobytes() == b[n].tobytes(), f"{name}.{n} differs"
    # the runs are not trivial: outputs move, and the plants touch the cup
    moving = [n for n in a.dtype.names if n != "time" and a[n].dtype.kind == "f" and np.ptp(a[n]) > 0]
    assert len(moving) >= 4, moving
    if name == "ArmPlant":
        assert a["cup_contact"].any() and a["handle_contact"].any()
    if name == "ReachLearner":
        assert np.max(np.abs(a["ep_shoulder"] - a["ep_desired_shoulder"])) > 1e-3, "exploration noise"


def test_the_learner_reference_input_is_the_generator_output():
    import make_reference

    got = read_csv(str(LEARNER_IN))
    want = make_reference.learner_input_signal()
    assert got.dtype.names == want.dtype.names
    for n in want.dtype.names:
        np.testing.assert_array_equal(got[n], want[n])


def rows(drv, fmu, steps, t0=0.0, inputs=None):
    """Steps `fmu` (FMI 2.0 or 3.0 driver), returning all outputs after every step as bits."""
    outs = drv.outputs()
    real = [drv.vr[o] for o in outs if drv.var[o].type in ("Real", "Float64")]
    boolean = [drv.vr[o] for o in outs if drv.var[o].type == "Boolean"]
    fmi3 = isinstance(fmu, FMU3Slave)
    get_real = fmu.getFloat64 if fmi3 else fmu.getReal
    out, t = [], t0
    for k in range(steps):
        for n, v in (inputs(k) if inputs else {}).items():
            drv.set(fmu, n, v)
        fmu.doStep(t, 0.01)
        t += 0.01
        out.append(tuple(np.float64(get_real(real)).view(np.uint64)) + tuple(fmu.getBoolean(boolean)))
    return out, t


def plant_inputs(k):
    s = math.radians(20 + 140 * ((k // 40) % 5) / 4)
    return {"ep_shoulder": s, "ep_elbow": math.radians(30 + 10 * ((k // 25) % 9))}


def learner_inputs(k):
    return {"shoulder": 1.2 + 0.5 * math.sin(0.03 * k), "elbow": 1.0 + 0.4 * math.cos(0.05 * k),
            "reward": 1.0 if k % 97 == 96 else 0.0, "trial_start": k % 97 == 0, "ability": 0.4}


INPUTS = {"ArmPlant": plant_inputs, "ArmPlantAnalytic": plant_inputs, "ReachLearner": learner_inputs}


@pytest.fixture(params=SHIPPED)
def twins(request):
    d2, d3 = Driver(request.param), Driver3(request.param)
    yield request.param, d2, d3
    d2.close()
    d3.close()


def test_fmu_state_round_trips_and_fmi2_bytes(twins):
    name, d2, d3 = twins
    inputs = INPUTS[name]
    f3 = d3.initialized()
    _, t = rows(d3, f3, 120, inputs=inputs)
    state = f3.getFMUState()
    blob = f3.serializeFMUState(state)
    after, _ = rows(d3, f3, 150, t, lambda k: inputs(k + 120))
    f3.setFMUState(state)
    again, _ = rows(d3, f3, 150, t, lambda k: inputs(k + 120))
    assert after == again, "get/set FMU state"
    other = d3.initialized(instance_name="other")
    s2 = other.deserializeFMUState(blob)
    other.setFMUState(s2)
    third, _ = rows(d3, other, 150, t, lambda k: inputs(k + 120))
    assert after == third, "serialize/deserialize into another instance"
    # the FMI 2.0 twin, driven the same way, serializes the same bytes, and they restore
    # an FMI 3.0 instance to the same continuation
    f2 = d2.initialized()
    _, t2 = rows(d2, f2, 120, inputs=inputs)
    blob2 = f2.serializeFMUState(f2.getFMUState())
    assert bytes(blob2) == bytes(blob)
    fourth = d3.initialized(instance_name="from-fmi2")
    s4 = fourth.deserializeFMUState(blob2)
    fourth.setFMUState(s4)
    assert rows(d3, fourth, 150, t, lambda k: inputs(k + 120))[0] == after
    # and the FMI 2.0 continuation is the same too
    assert rows(d2, f2, 150, t2, lambda k: inputs(k + 120))[0] == after
    for f, s in [(f3, state), (other, s2), (fourth, s4)]:
        f.freeFMUState(s)


def expect_error(call, *args):
    with pytest.raises(FMICallException) as e:
        call(*args)
    assert e.value.status == 3, f"status {e.value.status}"


def test_bad_arguments_are_errors_not_crashes(twins):
    name, _, d3 = twins
    f = d3.initialized()
    real_inputs = [v for v in d3.md.modelVariables if v.causality == "input" and v.type == "Float64"]
    out = d3.vr[d3.outputs()[0]]
    expect_error(f.setFloat64, [real_inputs[0].valueReference], [float("nan")])
    expect_error(f.setFloat64, [10_000], [0.0])
    expect_error(f.getFloat64, [10_000])
    expect_error(f.setFloat64, [out], [0.0])
    expect_error(f.setFloat64, [d3.vr["time"]], [1.0])
    expect_error(f.getFloat32, [real_inputs[0].valueReference])
    expect_error(f.getFloat64, [real_inputs[0].valueReference], 2)  # nValues != nValueReferences
    expect_error(f.doStep, 5.0, 0.01)
    expect_error(f.doStep, 0.0, -0.01)
    assert f.getFloat64([d3.vr["time"]]) == [0.0]
    f.doStep(0.0, 0.01)  # still usable
    assert f.getFloat64([d3.vr["time"]]) == [0.01]


def test_wrong_instantiation_token_is_refused(twins):
    _, _, d3 = twins
    fmu = FMU3Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=d3.dir,
                    modelIdentifier=d3.md.coSimulation.modelIdentifier, instanceName="bad")
    messages = []
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(logMessage=lambda env, status, cat, msg: messages.append((status, msg.decode())))
    assert any(s == 3 and "does not match" in m for s, m in messages), messages
    fmu.freeLibrary()
