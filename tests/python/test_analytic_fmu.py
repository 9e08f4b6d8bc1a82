"""ArmPlantAnalytic.fmu through fmpy: the common FMI behaviour, the same interface as ArmPlant,
FMU states, agreement with ArmPlant (rigid hand) on a contact-free EP sequence, and a short
`reach train --plant ArmPlantAnalytic.fmu`."""

import json
import math
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import test_fmi_common as common
from conftest import ROOT, STATED_SYSTEM, Driver, fmu_path
from test_crossval_master import reach_binary

# ArmPlant's parameters the analytic plant does not model: rapier's (substeps, the hand,
# contacts and their response, muscle limits, friction) and the open choices of the
# calibration (docs/calibration.md) that only ArmPlant implements.
RAPIER_ONLY = {
    "substeps", "finger_joints", "finger_stiffness", "hand_scale", "contact_frequency",
    "cup_friction", "cup_restitution", "handle_friction", "handle_restitution",
    "muscle_torque_max", "joint_friction", "cup_contact_parts", "handle_angle", "mirror",
    "gaze_start_x", "gaze_start_y", "gaze_start_z", "max_substeps",
    # the detour experiment's reward for a cup contact (docs/calibration.md v3.4): ArmPlant only
    "cup_contact_reward",
    # which hand part touched: ArmPlant only (the analytic plant has a rigid hand and reports
    # no touch parts; the master reads them when present)
    "handle_touch_part", "handle_touch_fingertip",
}


@pytest.fixture
def drv():
    d = Driver("ArmPlantAnalytic")
    yield d
    d.close()


def test_validates_and_behaves_like_every_shipped_fmu(drv):
    assert validate_fmu(str(fmu_path("ArmPlantAnalytic"))) == []
    common.test_model_description_contract(drv)
    common.test_calls_in_wrong_states_are_errors(drv)
    common.test_bad_arguments_are_errors_not_crashes(drv)
    common.test_wrong_guid_is_refused(drv)


def test_same_interface_as_armplant():
    """Every ArmPlant variable except the rapier-specific ones, with the same causality,
    variability, type, unit and start value."""
    a = {v.name: v for v in read_model_description(str(fmu_path("ArmPlant"))).modelVariables}
    b = {v.name: v for v in read_model_description(str(fmu_path("ArmPlantAnalytic"))).modelVariables}
    assert set(a) - RAPIER_ONLY == set(b)
    for n, v in b.items():
        w = a[n]
        assert (v.causality, v.variability, v.type, v.unit, v.start) == (w.causality, w.variability, w.type, w.unit, w.start), n


def test_fmu_state_roundtrip(drv):
    f = drv.initialized({"shoulder_start": 1.0, "elbow_start": 1.2})
    t = 0.0
    for k in range(30):
        drv.set(f, "ep_shoulder", 1.5)
        f.doStep(t, 0.01)
        t += 0.01
    blob = f.serializeFMUstate(f.getFMUstate())
    ref = []
    for k in range(30):
        f.doStep(t + k * 0.01, 0.01)
        ref.append(drv.get(f, "shoulder"))
    st = f.deSerializeFMUstate(blob)
    f.setFMUstate(st)
    again = []
    for k in range(30):
        f.doStep(t + k * 0.01, 0.01)
        again.append(drv.get(f, "shoulder"))
    assert again == ref


def test_agrees_with_rapier_rigid_hand_through_fmi():
    """The same contact-free EP sequence (cup moved out of reach) through fmpy: joint angles
    within 0.5 deg of ArmPlant with finger_joints=0 (rigid hand) and 4 substeps over 2 s (see models/tests/analytic.rs
    for why 4 substeps), and no touches."""
    ts = np.arange(0, 2.0 + 1e-9, 0.1)
    rows = [(t, 1.2 + 0.6 * math.sin(3 * t), 1.0 + 0.5 * math.cos(4 * t)) for t in ts]
    inp = np.array(rows, dtype=[("time", float), ("ep_shoulder", float), ("ep_elbow", float)])
    common_start = {"shoulder_start": 1.2, "elbow_start": 1.0, "cup_y": -1.0}
    out = ["shoulder", "elbow", "cup_contact", "handle_contact"]
    r = simulate_fmu(str(fmu_path("ArmPlant")), stop_time=2.0, output_interval=0.01, input=inp,
                     start_values=dict(common_start, finger_joints=0, substeps=4), output=out)
    a = simulate_fmu(str(fmu_path("ArmPlantAnalytic")), stop_time=2.0, output_interval=0.01, input=inp,
                     start_values=common_start, output=out)
    err = max(np.max(np.abs(r["shoulder"] - a["shoulder"])), np.max(np.abs(r["elbow"] - a["elbow"])))
    print(f"max joint difference {math.degrees(err):.3f} deg")
    assert math.degrees(err) < 0.5
    assert not (r["cup_contact"].any() or a["cup_contact"].any() or r["handle_contact"].any() or a["handle_contact"].any())


def test_reach_trains_on_the_analytic_plant(tmp_path):
    out = tmp_path / "run"
    # the system with only the paper's stated values: the default one binds calibrated
    # parameters (mirror, hand_scale) that only ArmPlant implements
    subprocess.run([str(reach_binary()), "train", "--quiet", "--cycles", "1500", "--system", str(STATED_SYSTEM), "--plant",
                    str(fmu_path("ArmPlantAnalytic")), "--out", str(out)], check=True, cwd=ROOT)
    run = json.loads((out / "run.json").read_text())
    assert run["plant"]["model_identifier"] == "ArmPlantAnalytic"
    ev = json.loads((out / "eval.json").read_text())["conditions"]
    # the analytic touch geometry refuses the same evaluation postures as ArmPlant's (57 valid)
    assert ev["before"]["valid_postures"] == 57
    rows = (out / "trials.csv").read_text().splitlines()[1:]
    assert sum(int(r.split(",")[3]) for r in rows) == 1500
