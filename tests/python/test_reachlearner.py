"""ReachLearner through fmpy: standalone simulation, state round trips, bad inputs."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import fmu_path

INPUTS = ["shoulder", "elbow", "gaze_pan", "gaze_tilt", "reward", "ability"]


def input_signal(n=500, seed=1):
    """Proprioception wandering over the joint space, gaze fixed, a reward every 97 steps."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.01
    s = math.radians(90) + 0.8 * np.sin(0.7 * t + rng.uniform())
    e = math.radians(80) + 0.6 * np.cos(1.1 * t)
    r = np.where(np.arange(n) % 97 == 96, 1.0, 0.0)
    return t, s, e, r


def drive(drv, fmu, n=500, t0=0.0, start=0):
    t, s, e, r = input_signal(n + start)
    vr = [drv.vr[k] for k in ["shoulder", "elbow", "gaze_pan", "gaze_tilt", "reward", "ability"]]
    out = [drv.vr[k] for k in drv.outputs()]
    rows = []
    tt = t0
    for k in range(start, start + n):
        fmu.setReal(vr, [s[k], e[k], 0.0, -0.5, r[k], 0.5])
        fmu.setBoolean([drv.vr["trial_start"]], [k % 97 == 0])
        fmu.doStep(tt, 0.01)
        tt += 0.01
        rows.append(tuple(np.float64(fmu.getReal(out)).view(np.uint64)))
    return rows, tt


def test_standalone_simulation_from_an_input_signal(tmp):
    t, s, e, r = input_signal(300)
    sig = np.array(
        list(zip(t, s, e, np.zeros_like(t), np.full_like(t, -0.5), r, np.full_like(t, 0.3))),
        dtype=[("time", float)] + [(k, float) for k in INPUTS],
    )
    res = simulate_fmu(str(fmu_path("ReachLearner")), stop_time=2.99, output_interval=0.01, input=sig)
    assert len(res) >= 299
    for k in ["ep_shoulder", "ep_elbow", "ep_desired_shoulder", "ep_desired_elbow", "value", "surprise"]:
        assert np.all(np.isfinite(res[k])), k
    # EPs stay inside the joint ranges (0..180 deg, 0..160 deg)
    assert res["ep_shoulder"].min() >= 0 and res["ep_shoulder"].max() <= math.pi + 1e-12
    assert res["ep_elbow"].min() >= 0 and res["ep_elbow"].max() <= math.radians(160) + 1e-12
    # exploration: the noisy EP differs from the desired one
    assert np.max(np.abs(res["ep_shoulder"] - res["ep_desired_shoulder"])) > 1e-3


def test_serialize_round_trip_is_bit_identical(learner):
    fmu = learner.initialized({"seed": 7})
    _, t = drive(learner, fmu, 200)
    st = fmu.getFMUState()
    blob = fmu.serializeFMUState(st)
    a, _ = drive(learner, fmu, 300, t, 200)
    other = learner.initialized({"seed": 7}, "other")
    s2 = other.deserializeFMUState(blob)
    other.setFMUState(s2)
    b, _ = drive(learner, other, 300, t, 200)
    assert a == b
    fmu.setFMUState(st)
    c, _ = drive(learner, fmu, 300, t, 200)
    assert a == c


def test_same_seed_same_outputs_other_seed_different(learner):
    a, _ = drive(learner, learner.initialized({"seed": 3}, "a"), 100)
    b, _ = drive(learner, learner.initialized({"seed": 3}, "b"), 100)
    c, _ = drive(learner, learner.initialized({"seed": 4}, "c"), 100)
    assert a == b and a != c


def test_nan_and_out_of_range_ability_are_errors(learner):
    fmu = learner.initialized()
    with pytest.raises(FMICallException):
        fmu.setReal([learner.vr["shoulder"]], [float("nan")])
    with pytest.raises(FMICallException):
        fmu.setReal([learner.vr["ability"]], [1.5])
    with pytest.raises(FMICallException):
        fmu.setReal([learner.vr["ability"]], [-0.1])
    fmu.doStep(0.0, 0.01)


def test_invalid_parameter_fails_initialization_with_a_message(learner):
    messages = []
    fmu = learner.new(messages=messages)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    learner.set(fmu, "shoulder_min", 2.0)
    learner.set(fmu, "shoulder_max", 1.0)
    with pytest.raises(FMICallException) as e:
        fmu.exitInitializationMode()
    assert e.value.status == 3
    errors = [m for st, _, m in messages if st == 3]
    assert errors, f"no error message logged: {messages}"
    assert any("shoulder_min" in m and "shoulder_max" in m for m in errors), errors
