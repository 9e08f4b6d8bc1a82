"""The paper's evaluation (design.md 3, evaluation.rs) of any policy through the environment:
64 trials from the 8 x 8 grid of cell centres over the learner's joint ranges
(min + (k + 1/2)(max - min)/8, shoulder-major), learning off (the policy is not updated),
each ending on the reward or after 600 cycles; postures touching the cup or handle right after
initialization are skipped and counted; time to reach = cycles x 0.01 s (a timeout counts
6 s); the mean over the valid postures; ``cup_hit``: a cup contact on a step before the
rewarded one. Also the Fig. 8 trial (from 90/90 deg) and its inversion leads, as ``reach
report`` measures them (analysis.rs, ``inversion_lead``: the largest inversion of EP_d with a
joint inversion of the same kind at most 0.3 s after it; wiggles under 2 deg ignored).
"""

from __future__ import annotations

import math

import numpy as np

from .env import DT, InvalidPosture, ReachEnv

GRID = 8
LEAD_MAX_SHIFT = 30
INVERSION_MIN_SWING_DEG = 2.0


def grid(env: ReachEnv, n: int = GRID):
    r = env.ranges
    s0, s1, e0, e1 = r["shoulder_min"], r["shoulder_max"], r["elbow_min"], r["elbow_max"]
    return [(s0 + (i + 0.5) * (s1 - s0) / n, e0 + (j + 0.5) * (e1 - e0) / n) for i in range(n) for j in range(n)]


def run_trial(env: ReachEnv, policy, posture, record=False):
    """One trial from ``posture`` with ``policy(obs) -> action``; None if the posture is invalid.
    With ``record``: the joint angles and the EPs of every step."""
    try:
        obs, info = env.reset(options={"posture": posture})
    except InvalidPosture:
        return None
    rows = []
    while True:
        action = policy(obs)
        if record:
            ep = env.eps(action)
            rows.append((env._out[0], env._out[1], float(ep[0]), float(ep[1])))
        obs, reward, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    out = {"start_shoulder": math.degrees(posture[0]), "start_elbow": math.degrees(posture[1]),
           "cycles": info["cycles"], "reached": bool(terminated), "cup_hit": bool(info["cup_hit"]), "valid": True}
    if "touch_part" in info:
        out["touch_part"] = info["touch_part"]
        out["touch_fingertip"] = info["touch_fingertip"]
    if record:
        out["rows"] = rows
    return out


def evaluate(env: ReachEnv, policy, n: int = GRID):
    """The 64-trial evaluation of ``policy``; a dict like a condition of eval.json."""
    trials = []
    for p in grid(env, n):
        t = run_trial(env, policy, p)
        if t is None:
            t = {"start_shoulder": math.degrees(p[0]), "start_elbow": math.degrees(p[1]), "cycles": 0,
                 "reached": False, "cup_hit": True, "valid": False}
        trials.append(t)
    valid = [t for t in trials if t["valid"]]
    mean = sum(t["cycles"] * DT for t in valid) / len(valid) if valid else math.nan
    return {"mean_time_s": mean, "cup_hits": sum(t["cup_hit"] for t in valid), "valid_postures": len(valid),
            "reached": sum(t["reached"] for t in valid), "trials": trials}


def turning_points(x, min_swing):
    """analysis.rs ``turning_points``: (index, kind, swing) of a zig-zag filter."""
    out = []
    if len(x) < 3:
        return out
    d, ext = 0, 0
    for k in range(1, len(x)):
        if d == 0:
            if x[k] - x[0] >= min_swing:
                d, ext = 1, k
            elif x[0] - x[k] >= min_swing:
                d, ext = -1, k
        elif d == 1:
            if x[k] >= x[ext]:
                ext = k
            elif x[ext] - x[k] >= min_swing:
                out.append([ext, 1, 0.0])
                d, ext = -1, k
        else:
            if x[k] <= x[ext]:
                ext = k
            elif x[k] - x[ext] >= min_swing:
                out.append([ext, -1, 0.0])
                d, ext = 1, k
    for i, tp in enumerate(out):
        a = x[tp[0]]
        end = out[i + 1][0] if i + 1 < len(out) else len(x) - 1
        seg = x[tp[0]:end + 1]
        tp[2] = a - min(seg) if tp[1] > 0 else max(seg) - a
    return out


def inversion_lead(leader, follower, dt=DT, min_swing=math.radians(INVERSION_MIN_SWING_DEG),
                   max_shift=LEAD_MAX_SHIFT):
    tl = sorted(turning_points(leader, min_swing), key=lambda t: -t[2])
    tf = turning_points(follower, min_swing)
    for li, lk, _ in tl:
        for fi, fk, _ in tf:
            if fk == lk and fi >= li and fi - li <= max_shift:
                return (fi - li) * dt
    return None


def fig8_leads(env: ReachEnv, policy, desired=None):
    """The Fig. 8 trial from 90/90 deg: the inversion leads (s) of the desired EP over the joint
    (shoulder, elbow), None where there is no such inversion (or the posture is invalid).
    ``desired(obs)`` gives the desired EPs (rad) if they are not the action's EPs (a
    deterministic policy's action is its desired EP)."""
    p = (math.radians(90.0), math.radians(90.0))
    t = run_trial(env, policy, p, record=True)
    if t is None:
        return None, None, None
    rows = np.array(t["rows"])
    leads = tuple(inversion_lead(list(rows[:, 2 + j]), list(rows[:, j])) for j in range(2))
    return leads[0], leads[1], t
