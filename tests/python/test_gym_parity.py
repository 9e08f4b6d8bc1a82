"""The strongest check of the Gymnasium environment (python/reach_gym): the ReachLearner FMU driven
as the policy through ReachEnv (its inputs from the observation, its EPs as the action, the
protocol in reach_gym.learner.train) reproduces `reach train`'s trials.csv bit for bit on the
same seed, system and start postures (`reach train --postures`), including invalid postures
skipped and the budget ending mid-trial. So the environment is the paper's protocol over FMI,
not a look-alike."""

import csv
import json
import math
import subprocess

import numpy as np
import pytest

from conftest import ROOT
from test_crossval_master import reach_binary

from reach_gym import ReachEnv
from reach_gym.learner import PaperLearner, train


def postures_file(path, n, seed):
    """`n` start postures (degrees, written with every digit) uniform over the joint ranges,
    plus a few inside the cup's region so that invalid ones occur."""
    rng = np.random.default_rng(seed)
    rows = [(float(rng.uniform(0, 180)), float(rng.uniform(0, 160))) for _ in range(n)]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["start_shoulder", "start_elbow"])
        for s, e in rows:
            w.writerow([repr(s), repr(e)])
    # the values as `reach` reads them: the decimal text parsed, then degrees -> rad
    return [(math.radians(float(repr(s))), math.radians(float(repr(e)))) for s, e in rows]


def read_trials(path):
    with open(path) as f:
        r = csv.DictReader(f)
        return [(int(x["trial"]), float(x["start_shoulder"]), float(x["start_elbow"]), int(x["cycles"]),
                 int(x["reached"]), int(x["cup_hit"])) for x in r]


@pytest.mark.parametrize("system,seed,cycles", [("paper", 5, 20000), ("paper-stated", 11, 5000)])
def test_reachlearner_through_the_env_reproduces_reach_train(tmp_path, system, seed, cycles):
    ssd = ROOT / "systems" / system / "SystemStructure.ssd"
    postures = postures_file(tmp_path / "postures.csv", 400, seed)
    out = tmp_path / "run"
    p = subprocess.run([str(reach_binary()), "train", "--quiet", "--no-report", "--cycles", str(cycles),
                        "--seed", str(seed), "--system", str(ssd), "--postures", str(tmp_path / "postures.csv"),
                        "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    want = read_trials(out / "trials.csv")

    env = ReachEnv(system=system, postures=postures)
    learner = PaperLearner(system=system, seed=seed)
    try:
        trials, summary = train(env, learner, cycles)
    finally:
        env.close()
        learner.close()
    got = [t.csv_row() for t in trials]
    assert summary["cycles"] == cycles
    assert len(got) == len(want), f"{len(got)} trials through the env, {len(want)} in trials.csv"
    for g, w in zip(got, want):
        assert g == w, f"trial {w[0]}: env {g} != reach {w}"
    # the run exercised the protocol's corners: contacts, timeouts, a last trial cut by the budget
    assert any(w[4] for w in want) and any(w[3] == 600 for w in want)
    assert sum(w[3] for w in want) == cycles
    # and the counters of summary.json: invalid postures skipped, contacts, learner steps (one
    # per cycle plus the extra step shown each reward)
    rs = json.loads((out / "summary.json").read_text())
    for k in ("trials", "contacts", "invalid_draws", "learner_steps"):
        assert summary[k] == rs[k], f"{k}: env {summary[k]}, reach {rs[k]}"
    assert system != "paper" or rs["invalid_draws"] > 0


def read_places(path):
    with open(path) as f:
        return [(float(x["cup_x"]), float(x["cup_y"])) for x in csv.DictReader(f)]


def test_per_trial_cup_places_through_the_env_reproduce_reach_train(tmp_path):
    """`reach train --cup-region` (beyond the paper): the ReachLearner FMU through ReachEnv, fed
    the run's places in order (`cups`, from trial_places.csv) and its postures, reproduces its
    trials.csv bit for bit: the place is set on the plant at each trial's reset, as the master
    sets it."""
    seed, cycles = 3, 20000
    postures = postures_file(tmp_path / "postures.csv", 200, seed)
    out = tmp_path / "run"
    region = "places:-0.06,0.33;0,0.33;-0.06,0.39;0,0.39"
    p = subprocess.run([str(reach_binary()), "train", "--quiet", "--no-report", "--cycles", str(cycles),
                        "--seed", str(seed), "--postures", str(tmp_path / "postures.csv"), "--cup-region", region,
                        "--eval-places", "places:0,0.3", "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    want = read_trials(out / "trials.csv")
    places = read_places(out / "trial_places.csv")
    assert len(places) == len(want) and len(set(places)) == 4, "every place drawn"
    env = ReachEnv(system="paper", postures=postures, cups=places)
    learner = PaperLearner(system="paper", seed=seed)
    try:
        trials, summary = train(env, learner, cycles)
    finally:
        env.close()
        learner.close()
    got = [t.csv_row() for t in trials]
    assert len(got) == len(want)
    for g, w in zip(got, want):
        assert g == w, f"trial {w[0]}: env {g} != reach {w}"
    assert any(w[4] for w in want)
