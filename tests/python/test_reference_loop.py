"""The researcher's reference loop (benches/reference/numpy_loop.py) against `reach train`.

The reference loop is an independent NumPy dense implementation of the learner (paper
eqs. 3-6) mastering ArmPlant.fmu through fmpy; `reach train` runs ReachLearner.fmu (Rust,
f32 actor, fast sparse updates) over the same plant FMU. On the same seed the two must
produce the same training run:

- the same start postures, exactly (both draw them from ChaCha8 seeded like
  `rand_chacha::ChaCha8Rng::seed_from_u64(seed)` and skip the same invalid postures);
- the same trial sequence: trial lengths, which trials reached the handle and which hit
  the cup, the same per-cycle ability, reward and contact flags;
- the same noisy EPs sent to the plant, within EP_TOL (below): the noise generators are
  the same xoshiro256** stream, so only floating-point rounding separates the two.

Why not bit-identical, and for how long the runs must agree: the two learners round
differently (NumPy's float32 matrix-vector product via BLAS, with its own summation order
and FMA, against Rust's sequential f32 sum; np.tanh against the Rust f32 rational tanh,
relative error < 1e-6; the Rust flushes of values below 1e-9 / 1e-17 / 1e-20, which the
reference does not do). That moves the EPs by about 1e-10 rad before the first reward (no
learning yet: surprise is 0 while the critic is 0) and by up to ~1e-7 rad afterwards,
since the plant (rapier, f32) rounds its state to f32 and one flipped rounding is a
posture difference of 1e-7 rad. The plant is not smooth, though: a grazing contact with the cup
switches on or off on a posture difference of one f32 ulp, and once the two plants
disagree about a contact the trajectories separate by 1e-3..1e-2 rad within a few cycles
(seen in a 20,000-cycle run with seed 1: the first contact-flag disagreement at cycle 2826,
EPs apart by up to 3e-2 rad afterwards, all 42 trial outcomes still equal). So the
assertions hold up to the first cycle where a contact flag or the reward differs, which
is a property of the plant, not a tolerance on the learner; the test demands that this
window covers the learning phase (at least MIN_CONTACTS rewarded trials), and for the
FMUs and the seed used here it is the whole run.
"""

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, STATED_SYSTEM, fmu_path
from test_crossval_master import reach_binary

REFERENCE = ROOT / "benches" / "reference" / "numpy_loop.py"
CYCLES = 5000  # first reward at cycle ~2400 with seed 1: about half the run is learning
SEED = 1
MIN_CONTACTS = 2  # rewarded trials that must lie inside the compared window

# Tolerance on the EPs (rad). Observed: <= 1e-9 rad before the first reward, <= 1.1e-7 rad
# after it (one f32 ulp of the plant's angles, amplified a little by the PD dynamics).
# 1e-5 rad is two orders above that and still below the smallest modelling difference we
# tried: mutants of the reference loop (eta 0.059, lambda 0.93, eq. 6 without the |.|,
# eq. 4's reward case as r + gamma v - v_prev, accumulating critic traces, no input cutoff)
# move the EPs by 3.4e-5 (cutoff) to 6e-2 rad within this run, all but one from the first
# learning step on (cycle 2406); one wrong noise sample moves an EP by ~1e-2 rad.
EP_TOL = 1e-5


def read_rows(path: Path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("reference_loop")
    # copies, so that both sides run the very same binaries even if target/fmu is rebuilt
    plant, learner = d / "ArmPlant.fmu", d / "ReachLearner.fmu"
    shutil.copy(fmu_path("ArmPlant"), plant)
    shutil.copy(fmu_path("ReachLearner"), learner)
    out = d / "reach"
    reach = subprocess.Popen(
        [str(reach_binary()), "train", "--quiet", "--no-report", "--cycles", str(CYCLES), "--seed", str(SEED),
         "--trace", "--system", str(STATED_SYSTEM), "--plant", str(plant), "--learner", str(learner), "--out", str(out)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    ref = subprocess.run(
        [sys.executable, str(REFERENCE), "--fmu", str(plant), "--cycles", str(CYCLES), "--seed", str(SEED), "--json",
         "--trace", str(d / "ref_trace.csv"), "--trials", str(d / "ref_trials.csv")],
        cwd=ROOT, capture_output=True, text=True,
    )
    _, err = reach.communicate()
    assert reach.returncode == 0, f"reach train failed:\n{err}"
    assert ref.returncode == 0, f"numpy_loop.py failed:\n{ref.stderr}"
    return {
        "summary": json.loads((out / "summary.json").read_text()),
        "trials": read_rows(out / "trials.csv"),
        "trace": read_rows(out / "trace.csv"),
        "ref": json.loads(ref.stdout),
        "ref_trials": read_rows(d / "ref_trials.csv"),
        "ref_trace": read_rows(d / "ref_trace.csv"),
    }


def agreement_window(trace, ref_trace):
    """Index of the first trace row where reward or a contact flag differs (len if none)."""
    for i, (a, b) in enumerate(zip(trace, ref_trace)):
        if any(float(a[k]) != float(b[k]) for k in ("reward", "handle_contact", "cup_contact")):
            return i
    return min(len(trace), len(ref_trace))


def test_reference_loop_runs_the_same_training_as_reach(runs):
    trace, ref_trace = runs["trace"], runs["ref_trace"]
    trials, ref_trials = runs["trials"], runs["ref_trials"]
    n = agreement_window(trace, ref_trace)
    whole = n == len(trace) == len(ref_trace) == CYCLES

    # Per cycle, inside the window: the same cycle, trial and ability exactly; reward and
    # flags equal by construction of the window; EPs within EP_TOL.
    worst = 0.0
    for i in range(n):
        a, b = trace[i], ref_trace[i]
        assert (int(a["cycle"]), int(a["trial"])) == (int(b["cycle"]), int(b["trial"])), f"trace row {i}"
        assert float(a["ability"]) == float(b["ability"]), f"trace row {i}: ability"
        for k in ("ep_shoulder", "ep_elbow"):
            diff = abs(float(a[k]) - float(b[k]))
            worst = max(worst, diff)
            assert diff <= EP_TOL, (
                f"cycle {a['cycle']} (trial {a['trial']}): {k} reach {a[k]} vs reference {b[k]} "
                f"(|diff| {diff:.3g} rad > {EP_TOL})")

    # Trials: every trial that ended inside the window is identical (start posture exactly,
    # length, reached, cup hit); the trial running at the window's end started identically.
    last = int(trace[n - 1]["trial"]) if n else 0
    complete = last if whole else last - 1
    assert len(trials) >= complete and len(ref_trials) >= complete
    for k in range(complete):
        a, b = trials[k], ref_trials[k]
        assert int(a["trial"]) == int(b["trial"]) == k + 1
        assert (float(a["start_shoulder"]), float(a["start_elbow"])) == (
            float(b["start_shoulder"]), float(b["start_elbow"])), f"trial {k + 1}: start posture"
        assert (int(a["cycles"]), int(a["reached"]), int(a["cup_hit"])) == (
            int(b["cycles"]), int(b["reached"]), int(b["cup_hit"])), f"trial {k + 1}: outcome {dict(a)} vs {dict(b)}"
    if not whole and last:
        a, b = trials[last - 1], ref_trials[last - 1]
        assert (float(a["start_shoulder"]), float(a["start_elbow"])) == (
            float(b["start_shoulder"]), float(b["start_elbow"])), f"trial {last}: start posture"

    # The window must cover learning: rewarded trials (surprise != 0 from the first one on).
    contacts = sum(int(t["reached"]) for t in trials[:complete])
    assert contacts >= MIN_CONTACTS, (
        f"the runs agree only up to cycle {n} ({contacts} rewarded trials inside): a contact "
        f"disagreement this early leaves the learning phase untested; choose another SEED")

    if whole:
        s, r = runs["summary"], runs["ref"]
        assert (s["cycles"], s["trials"], s["contacts"], s["invalid_draws"]) == (
            r["cycles"], r["trials"], r["contacts"], r["invalid_draws"])
        assert len(trials) == len(ref_trials) == r["trials"]
    print(f"reference loop vs reach, seed {SEED}: {n} of {CYCLES} cycles compared, {complete} trials "
          f"({contacts} rewarded) identical, max |EP diff| {worst:.2e} rad; reference {runs['ref']['reference_us']:.0f} "
          f"us/cycle")
