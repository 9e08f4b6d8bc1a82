"""ArmPlant as shipped, under fmpy, driven by a random controller nobody tuned (the same kinds of
EP sequences as orchestrator/fmu-host/tests/random_controller.rs, drawn here with NumPy from a
fixed seed): random start postures inside the joint ranges, EPs inside [min - 1 rad, max + 1 rad]
held for 1-60 steps, jumps between the ranges' edges and beyond, and sinusoids. Every fmi2DoStep
must succeed (fmpy raises on fmi2Error, e.g. "the physics diverged"), with the joint angles
within their ranges +- 0.1 rad and the speeds below 100 rad/s. In FMI 2.0 and 3.0, in the plant's
default world and in the mirrored one of systems/mirrored (mirror, hand_scale 1.3, handle_radius 0.03)."""

import math

import numpy as np
import pytest

from conftest import Driver, Driver3

SHOULDER = (0.0, math.pi)
ELBOW = (0.0, math.radians(160.0))
STEPS = 300
TRIALS = 40
DT = 0.01


def eps_of(rng: np.random.Generator) -> np.ndarray:
    """One trial's EPs (STEPS x 2), pieces drawn until the trial is full."""
    out = []
    wide = lambda r: rng.uniform(r[0] - 1.0, r[1] + 1.0)
    edges = lambda r: [r[0] - 1.0, r[0], r[1], r[1] + 1.0][rng.integers(4)]
    while len(out) < STEPS:
        kind = rng.choice(["hold", "hold", "hold", "edge", "sine"])
        if kind == "hold":
            out += [(wide(SHOULDER), wide(ELBOW))] * int(rng.integers(1, 61))
        elif kind == "edge":
            out += [(edges(SHOULDER), edges(ELBOW))] * int(rng.integers(1, 61))
        else:
            n = int(rng.integers(20, 301))
            amp, period, phase = rng.uniform(0, [2.6, 2.4]), rng.uniform(5, 200, 2), rng.uniform(0, 2 * math.pi, 2)
            k = np.arange(n)[:, None]
            mid = np.array([sum(SHOULDER) / 2, sum(ELBOW) / 2])
            out += list(map(tuple, mid + amp * np.sin(2 * math.pi * k / period + phase)))
    return np.array(out[:STEPS])


@pytest.mark.parametrize("version", [2, 3])
def test_a_random_controller_never_makes_the_plant_diverge(version):
    d = (Driver if version == 2 else Driver3)("ArmPlant")
    try:
        rng = np.random.default_rng(2026 + version)
        fmu = None
        worst = [0.0, 0.0]
        for trial in range(TRIALS):
            calibrated = trial % 2 == 1
            start = {"shoulder_start": rng.uniform(*SHOULDER), "elbow_start": rng.uniform(*ELBOW)}
            if calibrated:
                start.update({"mirror": True, "hand_scale": 1.3, "handle_radius": 0.03})
            if fmu is not None:
                fmu.terminate()
                fmu.freeInstance()
                d.instances.remove(fmu)
            fmu = d.initialized(start, instance_name=f"random{trial}")
            names = ["shoulder", "elbow", "shoulder_velocity", "elbow_velocity"]
            for k, (es, ee) in enumerate(eps_of(rng)):
                d.set(fmu, "ep_shoulder", es)
                d.set(fmu, "ep_elbow", ee)
                fmu.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
                q, e, vq, ve = (d.get(fmu, n) for n in names)
                where = f"FMI {version}, trial {trial} (start {start}), step {k}, EP ({es:.3f}, {ee:.3f})"
                assert SHOULDER[0] - 0.1 <= q <= SHOULDER[1] + 0.1 and ELBOW[0] - 0.1 <= e <= ELBOW[1] + 0.1, f"{where}: angles {q}, {e}"
                assert abs(vq) <= 100 and abs(ve) <= 100, f"{where}: speeds {vq}, {ve}"
                worst[0] = max(worst[0], -q, q - SHOULDER[1], -e, e - ELBOW[1])
                worst[1] = max(worst[1], abs(vq), abs(ve))
        print(f"FMI {version}: {TRIALS * STEPS} steps, deepest beyond a range {worst[0]:.4f} rad, fastest {worst[1]:.1f} rad/s")
    finally:
        d.close()
