"""ArmPlant through fmpy: the reference result, reset/replay and FMU-state round trips."""

import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv

from conftest import ROOT, fmu_path

REF = ROOT / "fmus" / "arm-plant" / "reference"


def ep_sequence(n=300, seed=3):
    """A deterministic EP sequence that moves both joints around."""
    rng = np.random.default_rng(seed)
    eps = []
    s, e = math.radians(90), math.radians(90)
    for k in range(n):
        if k % 40 == 0:
            s = math.radians(rng.uniform(10, 170))
            e = math.radians(rng.uniform(10, 150))
        eps.append((s, e))
    return eps


def run(drv, fmu, eps, t0=0.0):
    """Steps `fmu` through `eps`, returning every output after every step as raw bits."""
    outs = drv.outputs()
    reals = [drv.vr[o] for o in outs if drv.var[o].type == "Real"]
    bools = [drv.vr[o] for o in outs if drv.var[o].type == "Boolean"]
    vs, ve = drv.vr["ep_shoulder"], drv.vr["ep_elbow"]
    rows = []
    t = t0
    for s, e in eps:
        fmu.setReal([vs, ve], [s, e])
        fmu.doStep(t, 0.01)
        t += 0.01
        rows.append(tuple(np.float64(fmu.getReal(reals)).view(np.uint64)) + tuple(fmu.getBoolean(bools)))
    return rows, t


def test_simulate_reproduces_the_reference_result():
    """fmpy simulate with ArmPlant_in.csv reproduces ArmPlant_ref.csv (the cross-check files)
    exactly. ArmPlant_ref.csv was made by fmpy from this same FMU (make_reference.py): it is a
    snapshot that catches drift of the plant or of the FMU's replay, not wrong physics. The
    replay is deterministic and the CSV holds shortest round-trip decimals, so every value
    must come back bit for bit. The physics is checked independently elsewhere: closed forms
    and an independent RK4 arm in models/tests/physics.rs, ArmPlantAnalytic against ArmPlant
    in tests/python/test_analytic_fmu.py."""
    opt = dict(line.split(",", 1) for line in (REF / "ArmPlant_ref.opt").read_text().split() if "," in line)
    inp = read_csv(str(REF / "ArmPlant_in.csv"))
    ref = read_csv(str(REF / "ArmPlant_ref.csv"))
    res = simulate_fmu(
        str(fmu_path("ArmPlant")),
        start_time=float(opt["StartTime"]),
        stop_time=float(opt["StopTime"]),
        output_interval=float(opt["StepSize"]),
        input=inp,
        output=[n for n in ref.dtype.names if n != "time"],
    )
    assert len(res) == len(ref)
    assert set(ref.dtype.names) == set(res.dtype.names)
    for name in ref.dtype.names:
        a, b = res[name].astype(float), ref[name].astype(float)
        differ = np.flatnonzero(a != b)
        assert differ.size == 0, f"{name}: {differ.size} rows differ, first at t = {ref['time'][differ[0]]}: {a[differ[0]]!r} != {b[differ[0]]!r}"
    # The reference run is meant to touch the cup and then the handle.
    assert ref["cup_contact"].any() and ref["handle_contact"].any()
    first_cup = np.argmax(ref["cup_contact"])
    first_handle = np.argmax(ref["handle_contact"])
    assert first_cup < first_handle


def test_reset_and_replay_is_bit_identical(arm):
    eps = ep_sequence()
    fmu = arm.initialized({"shoulder_start": math.radians(40), "elbow_start": math.radians(60)})
    a, _ = run(arm, fmu, eps)
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    arm.set(fmu, "shoulder_start", math.radians(40))
    arm.set(fmu, "elbow_start", math.radians(60))
    fmu.exitInitializationMode()
    b, _ = run(arm, fmu, eps)
    assert a == b
    fresh = arm.initialized({"shoulder_start": math.radians(40), "elbow_start": math.radians(60)}, "fresh")
    c, _ = run(arm, fresh, eps)
    assert a == c, "a reset plant equals a fresh one"


def test_fmu_state_get_set_and_serialize_round_trips(arm):
    eps = ep_sequence(400)
    fmu = arm.initialized()
    _, t = run(arm, fmu, eps[:150])
    state = fmu.getFMUState()
    blob = fmu.serializeFMUState(state)
    after, _ = run(arm, fmu, eps[150:], t)
    fmu.setFMUState(state)
    again, _ = run(arm, fmu, eps[150:], t)
    assert after == again, "get/set FMU state"
    other = arm.initialized(instance_name="other")
    s2 = other.deserializeFMUState(blob)
    other.setFMUState(s2)
    third, _ = run(arm, other, eps[150:], t)
    assert after == third, "serialize/deserialize into another instance"
    fmu.freeFMUState(state)
    other.freeFMUState(s2)


def test_nan_input_is_an_error_and_changes_nothing(arm):
    from fmpy.fmi1 import FMICallException

    fmu = arm.initialized()
    eps = ep_sequence(50)
    a, t = run(arm, fmu, eps)
    state = fmu.getFMUState()
    with pytest.raises(FMICallException):
        fmu.setReal([arm.vr["ep_shoulder"]], [float("nan")])
    b, _ = run(arm, fmu, eps, t)
    fmu.setFMUState(state)
    c, _ = run(arm, fmu, eps, t)
    assert b == c
