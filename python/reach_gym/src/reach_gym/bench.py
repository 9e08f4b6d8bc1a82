"""The environment's step cost, beside ``reach bench``'s loop (the Rust master through the
``fmi`` crate): prints microseconds per step (and writes JSON with ``--json FILE``).

    python -m reach_gym.bench [--steps 20000] [--reach target/release/reach]

Measured, all on ArmPlant (FMI 2.0) of the default system, one thread:

* ``fmpy_calls_us``: the FMI calls of one plant step as fmpy makes them (fmi2SetReal of the two
  EPs, fmi2DoStep, fmi2GetReal of the 10 real outputs, fmi2GetBoolean of the 2 flags), timed
  alone: the plant's physics plus fmpy's ctypes marshalling;
* ``env_step_us``: ``ReachEnv.step`` (the same calls plus the action clip, the observation
  array and the info dict); ``env_python_us`` = the difference;
* ``gym_make_step_us``: the same through ``gymnasium.make`` (its OrderEnforcing and
  PassiveEnvChecker wrappers);
* ``vector_step_us``: per environment step of a ``SyncVectorEnv`` of 4;
* ``paper_loop_us``: one master cycle in Python (the ReachLearner FMU through fmpy as the
  policy + the env step), to set beside ``reach bench``'s ``loop_us`` (both FMUs through
  the ``fmi`` crate) and its ``plant_step_us``;
* ``reset_us``: one ``reset`` (fmi2Reset, the parameters, initialization).

The EPs are a recorded sequence of uniform random actions (the same for every measurement), so
the plant works as it does under a random policy.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import time

import numpy as np


def _actions(env, n, seed=0):
    rng = np.random.default_rng(seed)
    lo, hi = env.action_space.low, env.action_space.high
    return lo + rng.random((n, 2)) * (hi - lo)


def _time_env(env, acts, reset_every=600):
    env.reset(seed=1)
    t_step = 0.0
    k = 0
    for a in acts:
        t0 = time.perf_counter()
        obs, r, term, trunc, info = env.step(a)
        t_step += time.perf_counter() - t0
        k += 1
        if term or trunc or k % reset_every == 0:
            env.reset()
    return t_step / len(acts) * 1e6


def measure(steps=20000, system="paper"):
    import gymnasium as gym

    from .env import ReachEnv
    from .learner import PaperLearner

    out = {"steps": steps, "system": system}
    env = ReachEnv(system=system)
    acts = _actions(env, steps)
    out["env_step_us"] = _time_env(env, acts)

    # the FMI calls alone, as fmpy makes them for one env step
    env.reset(seed=1)
    set_ep, do_step, get_r, get_b = env._set_ep, env.plant.do_step, env._get_real, env._get_bool
    t = 0.0
    k = 0
    for a in acts:
        t0 = time.perf_counter()
        set_ep([float(a[0]), float(a[1])])
        do_step(k * 0.01, 0.01)
        r = get_r()
        get_b()
        t += time.perf_counter() - t0
        k += 1
        if r[9] > 0.5 or k >= 600:
            env.reset()
            k = 0
    out["fmpy_calls_us"] = t / steps * 1e6
    out["env_python_us"] = out["env_step_us"] - out["fmpy_calls_us"]

    t0 = time.perf_counter()
    n_reset = 200
    for i in range(n_reset):
        env.reset()
    out["reset_us"] = (time.perf_counter() - t0) / n_reset * 1e6
    env.close()

    genv = gym.make("ReachFMI/ArmReach-v0", system=system)
    out["gym_make_step_us"] = _time_env(genv, acts)
    genv.close()

    venv = gym.vector.SyncVectorEnv([lambda: ReachEnv(system=system) for _ in range(4)])
    venv.reset(seed=1)
    va = acts[: steps // 4 * 4].reshape(-1, 4, 2)
    t0 = time.perf_counter()
    for a in va:
        venv.step(a)
    out["vector_step_us"] = (time.perf_counter() - t0) / (len(va) * 4) * 1e6
    venv.close()

    # the paper's loop in Python: learner FMU + env (learning on, the schedule's ability)
    env = ReachEnv(system=system)
    learner = PaperLearner(system=system, seed=1)
    obs, info = env.reset(seed=1)
    reward, k = info["plant_reward"], 0
    t_learn = t_env = 0.0
    for c in range(steps):
        t0 = time.perf_counter()
        ep = learner.act(obs, reward, k == 0, 0.1 + 0.8 * c / steps)
        t1 = time.perf_counter()
        obs, reward, term, trunc, info = env.step(ep)
        t2 = time.perf_counter()
        t_learn += t1 - t0
        t_env += t2 - t1
        k += 1
        if term:
            learner.act(obs, reward, False, 0.1 + 0.8 * (c + 1) / steps)
        if term or trunc:
            obs, info = env.reset()
            reward, k = info["plant_reward"], 0
    out["paper_loop_us"] = (t_learn + t_env) / steps * 1e6
    out["paper_loop_learner_us"] = t_learn / steps * 1e6
    out["paper_loop_env_us"] = t_env / steps * 1e6
    env.close()
    learner.close()
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="reach-gym-bench", description="ReachEnv's step cost beside reach bench")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--system", default="paper")
    ap.add_argument("--reach", default=None, help="the reach binary for `reach bench` (default target/release/reach; 'none' skips)")
    ap.add_argument("--json", default=None, help="write the numbers to this file")
    a = ap.parse_args(argv)
    out = measure(a.steps, a.system)
    if a.reach != "none":
        from .ssp import repo_root, system_path
        exe = a.reach or str(repo_root() / "target" / "release" / "reach")
        try:
            p = subprocess.run([exe, "bench", "--json", "--no-reference", "--cycles", str(a.steps), "--system",
                                str(system_path(a.system))], capture_output=True, text=True, check=True)
            rb = json.loads(p.stdout)
            out["reach_bench"] = {k: rb[k] for k in ("loop_us", "plant_step_us", "learner_step_us", "plant_reset_init_us",
                                                      "cycles_per_s") if k in rb}
        except Exception as e:  # the binary may not be built
            out["reach_bench"] = f"not run: {e}"
    rows = [("ReachEnv.step (fmpy calls + Python)", out["env_step_us"]),
            ("  of which fmpy's FMI calls (set 2, doStep, get 10 + 2)", out["fmpy_calls_us"]),
            ("  of which the env's Python", out["env_python_us"]),
            ("gymnasium.make(...).step (with its wrappers)", out["gym_make_step_us"]),
            ("SyncVectorEnv(4), per env step", out["vector_step_us"]),
            ("reset (fmi2Reset, parameters, initialization)", out["reset_us"]),
            ("paper loop in Python: ReachLearner via fmpy + env step", out["paper_loop_us"]),
            ("  learner step via fmpy", out["paper_loop_learner_us"])]
    rb = out.get("reach_bench")
    if isinstance(rb, dict):
        rows += [("reach bench: one master cycle (fmi crate)", rb["loop_us"]),
                 ("reach bench: plant step (set + doStep + get)", rb["plant_step_us"]),
                 ("reach bench: learner step", rb["learner_step_us"]),
                 ("reach bench: plant reset + init", rb["plant_reset_init_us"])]
    print(f"{'what':60s} {'us/step':>9s}")
    for k, v in rows:
        print(f"{k:60s} {v:9.1f}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
