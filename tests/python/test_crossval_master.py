"""Cross-validation of `reach` by an independent master written in Python on fmpy's FMU2Slave.

`PyMaster` implements the master step and the trial protocol of docs/design.md (and the details
orchestrator/README.md documents) without any code of `reach`: it reads the parameters from
systems/paper-v2's parameter bindings (plant.ssv, learner.ssv), instantiates both FMUs with fmpy, and runs the evaluation and the
training protocol. The tests run `reach train` (release binary) on the same FMUs and demand
that trial outcomes, evaluation trajectories, every EP the learner issued (evaluation CSVs and
`trace.csv`) and the final learner state (fmi2SerializeFMUstate bytes) are bit-identical.

- (a) the 64-trial evaluation of the untrained learner (`before`);
- (b) a short training run from a fixed postures file (`--postures`): trials, trace and EPs,
  the evaluations after the 3rd contact (if any) and after training, the learner's final state;
- (c) `reach evaluate` of the saved learner state vs the Python master restoring the same
  bytes with fmi2DeSerializeFMUstate.
"""

import ctypes
import json
import math
import functools
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import ROOT, fmu_path

DT = 0.01
TIMEOUT = 600
# calibration v2.7's world (systems/paper-v2): the postures below were chosen in it (the
# default's cup, up and left since calibration v3, touches none of them)
SSD = ROOT / "systems" / "paper-v2" / "SystemStructure.ssd"
SSV_NS = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}

# docs/design.md's wiring: plant outputs -> learner inputs, learner EPs -> plant inputs.
PLANT_TO_LEARNER = ["shoulder", "elbow", "gaze_pan", "gaze_tilt", "reward"]
LEARNER_TO_PLANT = ["ep_shoulder", "ep_elbow"]


@functools.cache
def reach_binary() -> Path:
    """$REACH_BIN, or target/release/reach brought up to date with the sources (a stale
    binary would test old code; cargo returns at once when nothing changed)."""
    if "REACH_BIN" in os.environ:
        return Path(os.environ["REACH_BIN"])
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "reach"], cwd=ROOT, check=True)
    return ROOT / "target" / "release" / "reach"


def read_params(ssd: Path):
    """{component: [(variable, value)]}: each component's parameter bindings of the .ssd
    (component level, `source` .ssv files with the FMU's variable names), in file order."""
    out = {}
    for c in ET.parse(ssd).getroot().iter("{%s}Component" % SSD_NS["ssd"]):
        for b in c.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", SSD_NS):
            for p in ET.parse(ssd.parent / b.get("source")).getroot().iter("{%s}Parameter" % SSV_NS["ssv"]):
                (val,) = list(p)
                tag = val.tag.split("}")[1]
                v = val.get("value")
                value = float(v) if tag == "Real" else (v == "true") if tag == "Boolean" else int(v)
                out.setdefault(c.get("name"), []).append((p.get("name"), value))
    return out


class Component:
    """One FMU instance with preallocated value-reference arrays for the hot calls."""

    def __init__(self, path: Path, name: str):
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.var = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()

    def vrs(self, names):
        return (ctypes.c_uint * len(names))(*[self.var[n].valueReference for n in names])

    def set(self, name, value):
        v = self.var[name]
        if v.type == "Real":
            self.fmu.setReal([v.valueReference], [float(value)])
        elif v.type == "Boolean":
            self.fmu.setBoolean([v.valueReference], [bool(value)])
        else:
            self.fmu.setInteger([v.valueReference], [int(value)])

    def start(self, name, default):
        v = self.var.get(name)
        return float(v.start) if v is not None and v.start is not None else default

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


class PyMaster:
    """docs/design.md's master step and protocol over a plant and a learner FMU."""

    def __init__(self, plant: Path, learner: Path, seed: int = 1):
        params = read_params(SSD)
        self.plant_params = params.get("plant", [])
        self.L = Component(learner, "learner")
        self.P = Component(plant, "plant")
        L, P = self.L, self.P
        # the learner: instantiated and initialized once (system parameters, seed), never reset
        L.fmu.setupExperiment(startTime=0.0)
        for n, v in params.get("learner", []) + [("seed", seed % (2**31 - 1))]:
            L.set(n, v)
        L.fmu.enterInitializationMode()
        L.fmu.exitInitializationMode()
        lp = dict(params.get("learner", []))
        self.ranges = (
            (lp.get("shoulder_min", L.start("shoulder_min", 0.0)), lp.get("shoulder_max", L.start("shoulder_max", math.pi))),
            (lp.get("elbow_min", L.start("elbow_min", 0.0)), lp.get("elbow_max", L.start("elbow_max", math.radians(160)))),
        )
        self.learner_steps = 0
        self.plant_initialized = False
        # value references
        self.l_in_r = L.vrs(PLANT_TO_LEARNER + ["ability"])
        self.l_in_b = L.vrs(["trial_start", "learning"])
        self.l_out = L.vrs(["ep_shoulder", "ep_elbow", "ep_desired_shoulder", "ep_desired_elbow"])
        self.p_in = P.vrs(LEARNER_TO_PLANT)
        self.p_out_r = P.vrs(["shoulder", "elbow", "gaze_pan", "gaze_tilt", "fingertip_x", "fingertip_y", "fingertip_z", "reward"])
        self.p_out_b = P.vrs(["handle_contact", "cup_contact"])
        self.l_in_r_val = (ctypes.c_double * 6)()
        self.l_in_b_val = (ctypes.c_int * 2)()
        self.l_out_val = (ctypes.c_double * 4)()
        self.p_in_val = (ctypes.c_double * 2)()
        self.p_out_r_val = (ctypes.c_double * 8)()
        self.p_out_b_val = (ctypes.c_int * 2)()

    def close(self):
        self.P.close()
        self.L.close()

    # --- FMU calls -------------------------------------------------------------------------
    def read_plant(self):
        f = self.P.fmu
        f.fmi2GetReal(f.component, self.p_out_r, 8, self.p_out_r_val)
        f.fmi2GetBoolean(f.component, self.p_out_b, 2, self.p_out_b_val)

    def learner_step(self, ability, trial_start, learning):
        f, v, p = self.L.fmu, self.l_in_r_val, self.p_out_r_val
        v[0], v[1], v[2], v[3], v[4], v[5] = p[0], p[1], p[2], p[3], p[7], ability
        self.l_in_b_val[0], self.l_in_b_val[1] = int(trial_start), int(learning)
        f.fmi2SetReal(f.component, self.l_in_r, 6, v)
        f.fmi2SetBoolean(f.component, self.l_in_b, 2, self.l_in_b_val)
        f.fmi2DoStep(f.component, self.learner_steps * DT, DT, 1)
        f.fmi2GetReal(f.component, self.l_out, 4, self.l_out_val)
        self.learner_steps += 1

    def plant_step(self, t):
        f = self.P.fmu
        self.p_in_val[0], self.p_in_val[1] = self.l_out_val[0], self.l_out_val[1]
        f.fmi2SetReal(f.component, self.p_in, 2, self.p_in_val)
        f.fmi2DoStep(f.component, t, DT, 1)
        self.read_plant()

    def start_plant(self, s, e):
        """Reset and initialize the plant at a posture; False if it is invalid."""
        f = self.P.fmu
        if self.plant_initialized:
            f.reset()
        f.setupExperiment(startTime=0.0)
        for n, v in self.plant_params + [("shoulder_start", s), ("elbow_start", e)]:
            self.P.set(n, v)
        f.enterInitializationMode()
        f.exitInitializationMode()
        self.plant_initialized = True
        self.read_plant()
        return self.p_out_b_val[0] == 0 and self.p_out_b_val[1] == 0 and self.p_out_r_val[7] < 0.5

    def sample(self, k):
        p, b = self.p_out_r_val, self.p_out_b_val
        return [k * DT, p[0], p[1], p[4], p[5], p[6], None, None, None, None, int(b[1] != 0), int(b[0] != 0), p[7]]

    # --- the protocol ----------------------------------------------------------------------
    def trial(self, learning, ability_of, budget, counter, record=False, trace=None, trial_no=0):
        """One trial from an initialized plant. `counter` = [training cycles done]."""
        cycles, reached, cup_hit = 0, False, False
        rows = [self.sample(0)] if record else None
        while True:
            if not reached:
                if cycles >= TIMEOUT:
                    break
                if learning and counter[0] >= budget:
                    break
            ability = ability_of(counter[0])
            self.learner_step(ability, cycles == 0, learning)
            if record:
                rows[-1][6:10] = list(self.l_out_val)
            if reached:
                break
            self.plant_step(cycles * DT)
            cycles += 1
            if learning:
                counter[0] += 1
            reward = self.p_out_r_val[7] > 0.5
            cup = self.p_out_b_val[1] != 0
            if trace is not None:
                trace.append(
                    (counter[0], trial_no, ability, self.p_out_r_val[7], int(self.p_out_b_val[0] != 0), int(cup),
                     self.l_out_val[0], self.l_out_val[1])
                )
            if record:
                rows.append(self.sample(cycles))
            if reward:
                reached = True
            elif cup:
                cup_hit = True
        return cycles, reached, cup_hit, rows

    def grid(self):
        (s0, s1), (e0, e1) = self.ranges
        return [(s0 + (i + 0.5) * (s1 - s0) / 8, e0 + (j + 0.5) * (e1 - e0) / 8) for i in range(8) for j in range(8)]

    def evaluate(self, ability):
        """64 trials, learning off; the learner's FMU state is saved before and restored after."""
        state = self.L.fmu.getFMUstate()
        saved = self.learner_steps
        trials, traj = [], []
        for k, (s, e) in enumerate(self.grid()):
            deg = (math.degrees(s), math.degrees(e))
            if not self.start_plant(s, e):
                trials.append(dict(start_shoulder=deg[0], start_elbow=deg[1], cycles=0, reached=False, cup_hit=True, valid=False))
                continue
            c, r, h, rows = self.trial(False, lambda _c: ability, None, [0], record=True)
            traj += [[k, deg[0], deg[1]] + row for row in rows]
            trials.append(dict(start_shoulder=deg[0], start_elbow=deg[1], cycles=c, reached=r, cup_hit=h, valid=True))
        self.L.fmu.setFMUstate(state)
        self.L.fmu.freeFMUstate(state)
        self.learner_steps = saved
        valid = [t for t in trials if t["valid"]]
        total = 0.0
        for t in valid:
            total += t["cycles"] * DT
        cond = dict(
            mean_time_s=total / len(valid) if valid else float("nan"),
            cup_hits=sum(1 for t in valid if t["cup_hit"]),
            valid_postures=len(valid),
            trials=trials,
        )
        return cond, traj

    def train(self, cycles, postures_deg, a0=0.1, a1=0.9):
        """The training protocol from a postures list (degrees): returns everything `reach` writes."""
        ability_at = lambda c: a0 + (a1 - a0) * c / cycles
        res = {"trace": [], "trials": [], "evals": {}, "traj": {}}
        res["evals"]["before"], res["traj"]["before"] = self.evaluate(ability_at(0))
        counter, contacts, trials_done, invalid = [0], 0, 0, 0
        queue = [(math.radians(s), math.radians(e)) for s, e in postures_deg]
        while counter[0] < cycles and queue:
            s, e = queue.pop(0)
            if not self.start_plant(s, e):
                invalid += 1
                continue
            trial_no = trials_done + 1
            c, r, h, _ = self.trial(True, ability_at, cycles, counter, trace=res["trace"], trial_no=trial_no)
            trials_done = trial_no
            res["trials"].append((trial_no, math.degrees(s), math.degrees(e), c, int(r), int(h)))
            if r:
                contacts += 1
            if r and contacts == 3 and "after_3_contacts" not in res["evals"]:
                res["evals"]["after_3_contacts"], res["traj"]["after_3_contacts"] = self.evaluate(ability_at(counter[0]))
        res["evals"]["trained"], res["traj"]["trained"] = self.evaluate(ability_at(cycles))
        st = self.L.fmu.getFMUstate()
        res["state"] = self.L.fmu.serializeFMUstate(st)
        self.L.fmu.freeFMUstate(st)
        res["counts"] = dict(cycles=counter[0], trials=trials_done, contacts=contacts, invalid=invalid,
                             learner_steps=self.learner_steps)
        return res


# --- reading reach's files ---------------------------------------------------------------------
def fnum(x):
    return None if x == "" else float(x)


def read_csv_rows(path):
    lines = Path(path).read_text().splitlines()
    return lines[0].split(","), [[fnum(x) for x in l.split(",")] for l in lines[1:]]


def same(a, b):
    """Bit-for-bit equality of two numbers (None = missing)."""
    if a is None or b is None:
        return a is None and b is None
    return float(a) == float(b) or (math.isnan(float(a)) and math.isnan(float(b)))


def assert_rows_equal(ours, theirs, what):
    assert len(ours) == len(theirs), f"{what}: {len(ours)} rows (Python) vs {len(theirs)} (reach)"
    for i, (a, b) in enumerate(zip(ours, theirs)):
        assert len(a) == len(b), f"{what} row {i}: {a} vs {b}"
        for j, (x, y) in enumerate(zip(a, b)):
            assert same(x, y), f"{what} row {i} column {j}: Python {x!r} vs reach {y!r}"


def assert_condition_equal(ours, theirs, what):
    for k in ("cup_hits", "valid_postures"):
        assert ours[k] == theirs[k], f"{what}.{k}: Python {ours[k]} vs reach {theirs[k]}"
    assert same(ours["mean_time_s"], theirs["mean_time_s"]), f"{what}.mean_time_s"
    assert len(ours["trials"]) == len(theirs["trials"]) == 64
    for i, (a, b) in enumerate(zip(ours["trials"], theirs["trials"])):
        for k in ("start_shoulder", "start_elbow", "cycles", "reached", "cup_hit", "valid"):
            assert same(a[k], b[k]), f"{what} trial {i} {k}: Python {a[k]} vs reach {b[k]}"


# Fixed postures (degrees) for the short training run on systems/paper-v2; some touch the
# cup (invalid, skipped). (25, 45), (35, 35) and (25, 40) start just below the handle and reach
# it within 25 cycles, so the third contact (and its evaluation) happens in the short run; the
# rest keep the run going to its 2500-cycle budget.
POSTURES = [(25, 45), (35, 35), (25, 40), (30, 70), (120, 40), (56.25, 50), (150, 100), (20, 60), (90, 90),
            (35, 75), (10, 130), (160, 20), (40, 65), (100, 120), (25, 80), (70, 30), (140, 60), (60, 140),
            (80, 20), (130, 130), (170, 90), (15, 30), (110, 75)]
CYCLES = 2500


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("crossval")
    # copies, so that both masters run the very same binaries even if target/fmu is rebuilt
    plant, learner = d / "ArmPlant.fmu", d / "ReachLearner.fmu"
    shutil.copy(fmu_path("ArmPlant"), plant)
    shutil.copy(fmu_path("ReachLearner"), learner)
    pfile = d / "postures.csv"
    pfile.write_text("start_shoulder,start_elbow\n" + "".join(f"{s},{e}\n" for s, e in POSTURES))
    out = d / "reach"
    subprocess.run(
        [str(reach_binary()), "train", "--quiet", "--cycles", str(CYCLES), "--postures", str(pfile), "--trace",
         "--system", str(SSD), "--plant", str(plant), "--learner", str(learner), "--out", str(out)],
        check=True, cwd=ROOT,
    )
    m = PyMaster(plant, learner, seed=1)
    try:
        py = m.train(CYCLES, POSTURES)
    finally:
        m.close()
    return out, py, plant, learner, d


def test_untrained_evaluation_matches_reach(runs):
    """(a) The 64-trial evaluation of the untrained learner: outcomes and every trajectory row
    (angles, fingertip, EPs issued, desired EPs, contacts, reward) are bit-identical."""
    out, py, *_ = runs
    ev = json.loads((out / "eval.json").read_text())["conditions"]
    assert_condition_equal(py["evals"]["before"], ev["before"], "before")
    _, rows = read_csv_rows(out / "eval_before.csv")
    assert_rows_equal(py["traj"]["before"], rows, "eval_before.csv")
    eps = sum(1 for r in rows if r[9] is not None)
    print(f"before: {ev['before']['valid_postures']} valid postures, {len(rows)} samples, {eps} EPs identical")
    assert eps > 1000


def test_short_training_matches_reach(runs):
    """(b) Training from a fixed postures list: trials.csv, every cycle of trace.csv (ability,
    reward, contacts and the EPs the plant was stepped with), the later evaluations and the
    learner's final serialized FMU state are bit-identical."""
    out, py, *_ = runs
    _, trials = read_csv_rows(out / "trials.csv")
    assert_rows_equal(py["trials"], trials, "trials.csv")
    _, trace = read_csv_rows(out / "trace.csv")
    assert_rows_equal(py["trace"], trace, "trace.csv")
    ev = json.loads((out / "eval.json").read_text())["conditions"]
    for name in ("after_3_contacts", "trained"):
        if ev.get(name) is None:
            assert name not in py["evals"], f"Python ran '{name}', reach did not"
            continue
        assert_condition_equal(py["evals"][name], ev[name], name)
        _, rows = read_csv_rows(out / f"eval_{name}.csv")
        assert_rows_equal(py["traj"][name], rows, f"eval_{name}.csv")
    assert py["state"] == (out / "learner_state.bin").read_bytes(), "final learner state differs"
    summary = json.loads((out / "summary.json").read_text())
    c = py["counts"]
    assert (summary["cycles"], summary["trials"], summary["contacts"], summary["invalid_draws"], summary["learner_steps"]) == (
        c["cycles"], c["trials"], c["contacts"], c["invalid"], c["learner_steps"])
    print(f"training: {c}, {len(trace)} trace rows identical, evaluations {sorted(py['evals'])}")
    assert "after_3_contacts" in py["evals"]
    assert c["invalid"] >= 1 and c["cycles"] == CYCLES


def test_reach_evaluate_of_saved_state_matches(runs):
    """(c) `reach evaluate --state learner_state.bin` vs the Python master restoring the same
    bytes (fmi2DeSerializeFMUstate) and evaluating at ability 0.9."""
    out, py, plant, learner, d = runs
    ev_dir = d / "evaluate"
    subprocess.run(
        [str(reach_binary()), "evaluate", "--quiet", "--state", str(out / "learner_state.bin"), "--system", str(SSD),
         "--plant", str(plant), "--learner", str(learner), "--out", str(ev_dir), "--name", "saved"],
        check=True, cwd=ROOT,
    )
    m = PyMaster(plant, learner, seed=1)
    try:
        st = m.L.fmu.deSerializeFMUstate(py["state"])
        m.L.fmu.setFMUstate(st)
        m.L.fmu.freeFMUstate(st)
        m.learner_steps = json.loads((out / "learner_state.json").read_text())["learner_steps"]
        cond, traj = m.evaluate(0.9)
    finally:
        m.close()
    ev = json.loads((ev_dir / "eval.json").read_text())["conditions"]["saved"]
    assert_condition_equal(cond, ev, "saved")
    _, rows = read_csv_rows(ev_dir / "eval_saved.csv")
    assert_rows_equal(traj, rows, "eval_saved.csv")


@pytest.mark.parametrize("ssd", [SSD, ROOT / "systems" / "paper" / "SystemStructure.ssd"])
def test_system_wiring_is_designs(ssd):
    """The Python master wires docs/design.md's connections; the .ssd it reads and the default
    one have exactly those."""
    conns = set()
    # (the file's comments hold "--", which strict XML parsers refuse: drop them first)
    text = re.sub(r"<!--.*?-->", "", ssd.read_text(), flags=re.S)
    for c in ET.fromstring(text.encode()).iter("{%s}Connection" % SSD_NS["ssd"]):
        conns.add((c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector")))
    want = {("plant", v, "learner", v) for v in PLANT_TO_LEARNER} | {("learner", v, "plant", v) for v in LEARNER_TO_PLANT}
    assert conns == want
