"""FMI behaviour every shipped FMU must have, checked through fmpy."""

import ctypes

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import SHIPPED, Driver, capturing_callbacks, fmu_path


@pytest.fixture(params=SHIPPED)
def drv(request):
    d = Driver(request.param)
    yield d
    d.close()


@pytest.mark.parametrize("name", SHIPPED)
def test_fmpy_validate_reports_no_problems(name):
    problems = validate_fmu(str(fmu_path(name)))
    assert problems == [], problems


def test_model_description_contract(drv):
    md = drv.md
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.modelExchange is None
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.defaultExperiment.stepSize == "0.01" or float(md.defaultExperiment.stepSize) == 0.01
    for v in md.modelVariables:
        if v.type == "Real" and v.unit == "rad":
            assert v.displayUnit == "deg", v.name


def expect_error(call, *args, **kw):
    with pytest.raises(FMICallException) as e:
        call(*args, **kw)
    assert e.value.status == 3, f"{call.__name__}: status {e.value.status}"


def test_calls_in_wrong_states_are_errors(drv):
    """FMI 2.0 co-simulation state machine: each row is a call the standard forbids in the
    state the instance is in; each must return fmi2Error (and the instance stays usable)."""
    some_output = drv.outputs()[0]
    ovr = [drv.vr[some_output]]
    fmu = drv.new()
    # instantiated
    expect_error(fmu.doStep, 0.0, 0.01)
    expect_error(fmu.exitInitializationMode)
    expect_error(fmu.terminate)
    if drv.var[some_output].type == "Real":
        expect_error(fmu.getReal, ovr)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    # initializationMode
    expect_error(fmu.setupExperiment, startTime=0.0)
    expect_error(fmu.enterInitializationMode)
    expect_error(fmu.doStep, 0.0, 0.01)
    expect_error(fmu.terminate)
    fmu.exitInitializationMode()
    # stepComplete
    expect_error(fmu.enterInitializationMode)
    expect_error(fmu.exitInitializationMode)
    expect_error(fmu.setupExperiment, startTime=0.0)
    params = [v for v in drv.md.modelVariables if v.causality == "parameter" and v.type == "Real"]
    expect_error(fmu.setReal, [params[0].valueReference], [1.0])
    fmu.doStep(0.0, 0.01)
    fmu.terminate()
    # terminated
    expect_error(fmu.doStep, 0.01, 0.01)
    expect_error(fmu.terminate)
    fmu.reset()
    # back to instantiated: a full run works again
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 0.01)


def test_bad_arguments_are_errors_not_crashes(drv):
    fmu = drv.initialized()
    real_inputs = [v for v in drv.md.modelVariables if v.causality == "input" and v.type == "Real"]
    expect_error(fmu.setReal, [real_inputs[0].valueReference], [float("nan")])
    expect_error(fmu.setReal, [real_inputs[0].valueReference], [float("inf")])
    expect_error(fmu.setReal, [10_000], [0.0])
    expect_error(fmu.getReal, [10_000])
    expect_error(fmu.setReal, [drv.vr[drv.outputs()[0]]], [0.0])
    expect_error(fmu.doStep, 5.0, 0.01)  # wrong communication point
    expect_error(fmu.doStep, 0.0, -0.01)
    fmu.doStep(0.0, 0.01)  # still usable


def test_wrong_guid_is_refused(drv):
    from fmpy.fmi2 import FMU2Slave

    messages = []
    fmu = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=drv.dir,
                    modelIdentifier=drv.md.coSimulation.modelIdentifier, instanceName="bad")
    with pytest.raises(Exception, match="Failed to instantiate model"):  # fmpy: fmi2Instantiate gave NULL
        fmu.instantiate(callbacks=capturing_callbacks(messages), loggingOn=True)
    errors = [m for st, _, m in messages if st == 3]
    assert any("{00000000-0000-0000-0000-000000000000}" in m and drv.md.guid in m for m in errors), messages
