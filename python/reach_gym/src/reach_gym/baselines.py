"""The baselines experiment (docs/baselines.md): PPO and SAC (Stable-Baselines3, default
hyperparameters unless ``--sac-train-freq``/``--sac-gradient-steps`` say otherwise, CPU, one
thread) trained on ``ReachEnv`` (``--system``, default ``paper-stated``) for the paper's budget
of 400,000 steps per seed, evaluated with the paper's protocol (reach_gym.evaluate: the 8 x 8 grid, the
policy frozen and deterministic, mean time to reach, cup hits, Fig. 8 leads) every
``--eval-every`` steps, against ``reach train --seeds`` (the paper's learner, the ReachLearner
FMU, run by the Rust master on the same system and seeds; its own evaluations).

    python -m reach_gym.baselines --out runs/baselines            # everything (hours)
    python -m reach_gym.baselines --steps 20000 --seeds 1 --out /tmp/b   # a quick check

Results (in ``--out``): ``curve.csv`` (one row per evaluation: learner, seed, step,
mean_time_s, cup_hits, reached, valid), ``results.csv`` (one row per trained learner and seed:
the final evaluation, Fig. 8 leads, wall time, steps per second, the share of the wall time
spent in the environment's step), ``curve.png``/``.svg``, ``table.md``; ``reach/`` is the
``reach train --seeds`` folder. A (learner, seed) already in results.csv is skipped, so an
interrupted run continues where it stopped (an RL run from its last checkpoint in
``checkpoints/``). ``--report-only`` redraws the figure and the table. Needs the baselines' install
(python/reach_gym/requirements-baselines.txt).

Environment for the RL baselines: ``ReachEnv(system, normalize=True)`` (observation and
action scaled to [-1, 1], absolute EPs, no velocities: the paper's POMDP), wrapped in
``Monitor``. The policies see the same observations as the paper's learner (joint angles and
gaze), get the same sparse reward and the same 600-step trials from random valid postures.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

CURVE_COLS = ["learner", "seed", "step", "mean_time_s", "cup_hits", "reached", "valid", "eval_wall_s"]
RESULT_COLS = ["learner", "seed", "steps", "mean_time_s", "cup_hits", "reached", "valid", "before_mean_time_s",
               "after_3_contacts_mean_time_s", "lead_shoulder_s", "lead_elbow_s", "wall_s", "train_wall_s",
               "steps_per_s", "env_step_share", "env_us_per_step"]
PAPER = {"before": 1.79, "after_3_contacts": 1.40, "trained": 0.47, "cup_hits": 13, "lead_shoulder_s": 0.10,
         "lead_elbow_s": 0.06}


def _append(path: Path, cols, row):
    new = not path.exists()
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        if new:
            w.writeheader()
        w.writerow({k: row.get(k, "") for k in cols})


def _read(path: Path):
    if not path.exists():
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


class TimedStep:
    """A wrapper counting the wall time spent in the environment's ``step`` (fmpy's FMI calls,
    the plant's physics and the Python around them)."""

    def __new__(cls, env):
        import gymnasium as gym

        class _Timed(gym.Wrapper):
            def __init__(self, env):
                super().__init__(env)
                self.step_s = 0.0
                self.steps = 0

            def step(self, action):
                t0 = time.perf_counter()
                out = self.env.step(action)
                self.step_s += time.perf_counter() - t0
                self.steps += 1
                return out

        return _Timed(env)


def make_env(system, set_args=None):
    from .env import ReachEnv
    return ReachEnv(system=system, set=set_args, normalize=True)


def guarded_env(system, set_args=None):
    """``make_env`` behind a guard for the plant's failures: when ``fmi2DoStep`` fails (ArmPlant
    reports "the physics diverged" when a policy drives the joints to some 50 rad/s with EPs at
    the range's ends), the trial ends as ``truncated`` with reward 0 and counts as a timeout
    (``info["cycles"]`` = the timeout, so the evaluation counts 6 s; ``info["plant_error"]``),
    and a fresh FMU instance replaces the failed one (seeded deterministically by the count).
    ``errors`` counts them. Attributes of the ReachEnv (``ranges``, ``eps``, ...) pass through."""
    import gymnasium as gym
    from fmpy.fmi1 import FMICallException

    class _Guard(gym.Wrapper):
        def __init__(self):
            super().__init__(make_env(system, set_args))
            self.errors = 0
            self._last = (None, {})

        def __getattr__(self, name):
            if name == "env" or name.startswith("__"):
                raise AttributeError(name)
            return getattr(self.env, name)

        def reset(self, **kw):
            obs, info = self.env.reset(**kw)
            self._last = (obs, info)
            return obs, info

        def step(self, action):
            try:
                obs, r, term, trunc, info = self.env.step(action)
            except FMICallException:
                self.errors += 1
                timeout = self.env.timeout
                try:
                    self.env.close()
                except Exception:
                    pass
                self.env = make_env(system, set_args)
                self.env.reset(seed=1_000_003 * self.errors)
                obs, info = self._last
                info = dict(info, plant_error=True, reached=False, cycles=timeout, time_to_reach_s=timeout * 0.01)
                return obs, 0.0, False, True, info
            self._last = (obs, info)
            return obs, r, term, trunc, info

    return _Guard()


def rl_run(algo: str, seed: int, steps: int, eval_every: int, system, out: Path, set_args=None, quiet=False,
           algo_kwargs=None):
    """Train ``algo`` for ``steps`` steps with an evaluation at 0, every ``eval_every`` steps and
    at the end. After each evaluation the model (and SAC's replay buffer) is checkpointed in
    ``out/checkpoints``; an interrupted run continues from its last checkpoint (the result is
    then not bit-identical to an uninterrupted run: the environment restarts at a new trial)."""
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.monitor import Monitor

    from .evaluate import evaluate, fig8_leads

    torch.set_num_threads(1)
    t_start = time.perf_counter()
    guard = guarded_env(system, set_args)
    timed = TimedStep(guard)
    env = Monitor(timed)
    eval_env = guarded_env(system, set_args)
    cls = {"ppo": PPO, "sac": SAC}[algo]
    ck = out / "checkpoints" / f"{algo}-seed-{seed}"
    state = {"step": 0, "wall_s": 0.0, "eval_s": 0.0, "step_s": 0.0, "env_steps": 0, "before_mean_time_s": None,
             "plant_errors": 0, "eval_plant_errors": 0}
    if (ck / "state.json").exists():
        state = json.loads((ck / "state.json").read_text())
        model = cls.load(ck / "model.zip", env=env, device="cpu")
        if algo == "sac" and (ck / "replay.pkl").exists():
            model.load_replay_buffer(ck / "replay.pkl")
        if not quiet:
            print(f"{algo} seed {seed}: continuing from the checkpoint at step {state['step']}", flush=True)
    else:
        model = cls("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **(algo_kwargs or {}))
    eval_s = [0.0]

    def policy(obs):
        return model.predict(obs, deterministic=True)[0]

    def wall():
        return state["wall_s"] + time.perf_counter() - t_start

    def do_eval(step):
        t0 = time.perf_counter()
        c = evaluate(eval_env, policy)
        dt = time.perf_counter() - t0
        eval_s[0] += dt
        _append(out / "curve.csv", CURVE_COLS, {"learner": algo, "seed": seed, "step": step,
                                               "mean_time_s": c["mean_time_s"], "cup_hits": c["cup_hits"],
                                               "reached": c["reached"], "valid": c["valid_postures"],
                                               "eval_wall_s": round(dt, 2)})
        if not quiet:
            print(f"{algo} seed {seed} step {step}: mean time {c['mean_time_s']:.3f} s, {c['reached']}/{c['valid_postures']} reached, "
                  f"{c['cup_hits']} cup hits ({wall():.0f} s)", flush=True)
        return c

    def checkpoint(step):
        ck.mkdir(parents=True, exist_ok=True)
        model.save(ck / "model.zip")
        if algo == "sac":
            model.save_replay_buffer(ck / "replay.pkl")
        st = dict(state, step=step, wall_s=wall(), eval_s=state["eval_s"] + eval_s[0],
                  step_s=state["step_s"] + timed.step_s, env_steps=state["env_steps"] + timed.steps,
                  plant_errors=state.get("plant_errors", 0) + guard.errors,
                  eval_plant_errors=state.get("eval_plant_errors", 0) + eval_env.errors)
        (ck / "state.json").write_text(json.dumps(st) + "\n")

    class Every(BaseCallback):
        def __init__(self):
            super().__init__()
            self.next = (state["step"] // eval_every + 1) * eval_every

        def _on_step(self):
            if self.num_timesteps >= self.next and self.num_timesteps < steps:
                do_eval(self.num_timesteps)
                checkpoint(self.num_timesteps)
                self.next += eval_every
            return True

    if state["step"] == 0:
        state["before_mean_time_s"] = do_eval(0)["mean_time_s"]
    model.learn(total_timesteps=steps - model.num_timesteps, callback=Every(), reset_num_timesteps=False)
    final = do_eval(steps)
    ls, le, _ = fig8_leads(eval_env, policy)
    total_wall = wall()
    total_eval = state["eval_s"] + eval_s[0]
    train_wall = total_wall - total_eval
    step_s = state["step_s"] + timed.step_s
    env_steps = state["env_steps"] + timed.steps
    (out / "models").mkdir(parents=True, exist_ok=True)
    model.save(out / "models" / f"{algo}-seed-{seed}")
    # PPO collects whole rollouts of n_steps (2048): it stops at the first multiple past ``steps``.
    done_steps = model.num_timesteps
    row = {"learner": algo, "seed": seed, "steps": done_steps, "mean_time_s": final["mean_time_s"],
           "cup_hits": final["cup_hits"], "reached": final["reached"], "valid": final["valid_postures"],
           "before_mean_time_s": state["before_mean_time_s"], "lead_shoulder_s": "" if ls is None else ls,
           "lead_elbow_s": "" if le is None else le, "wall_s": round(total_wall, 1), "train_wall_s": round(train_wall, 1),
           "steps_per_s": round(done_steps / train_wall, 1), "env_step_share": round(step_s / train_wall, 3),
           "env_us_per_step": round(step_s / max(env_steps, 1) * 1e6, 1)}
    _append(out / "results.csv", RESULT_COLS, row)
    _append(out / "plant_errors.csv", ["learner", "seed", "training_plant_errors", "evaluation_plant_errors"],
            {"learner": algo, "seed": seed, "training_plant_errors": state.get("plant_errors", 0) + guard.errors,
             "evaluation_plant_errors": state.get("eval_plant_errors", 0) + eval_env.errors})
    env.close()
    eval_env.close()
    return row


def reach_runs(reach_bin: Path, seeds, steps, system, out: Path, quiet=False):
    """``reach train --seeds N`` (one thread, with its reports for the Fig. 8 leads) into
    ``out/reach``; rows of results.csv and curve.csv from each seed's eval.json,
    summary.json and report.json."""
    d = out / "reach"
    ssd = system_file(system)
    if not all((d / f"seed-{s}" / "eval.json").exists() for s in seeds):
        if d.exists():
            import shutil
            shutil.rmtree(d)
        t0 = time.perf_counter()
        cmd = [str(reach_bin), "train", "--quiet", "--seeds", str(len(seeds)), "--seed", str(seeds[0]), "--threads", "1",
               "--cycles", str(steps), "--system", str(ssd), "--out", str(d)]
        subprocess.run(cmd, check=True)
        (out / "reach_wall_s.txt").write_text(f"{time.perf_counter() - t0:.1f}\n")
    for s in seeds:
        sd = d / f"seed-{s}"
        ev = json.loads((sd / "eval.json").read_text())["conditions"]
        summ = json.loads((sd / "summary.json").read_text())
        leads = {}
        lj = sd / "fig8_lead.json"
        if lj.exists():
            leads = json.loads(lj.read_text())
        moments = {m["condition"]: m for m in summ.get("evaluations", [])}
        for cond in ("before", "after_3_contacts", "trained"):
            c = ev.get(cond)
            if c is None:
                continue
            _append(out / "curve.csv", CURVE_COLS, {"learner": "reach", "seed": s, "step": moments.get(cond, {}).get("at_cycle", ""),
                                                   "mean_time_s": c["mean_time_s"], "cup_hits": c["cup_hits"],
                                                   "reached": sum(t["reached"] for t in c["trials"] if t["valid"]),
                                                   "valid": c["valid_postures"]})
        tr = ev["trained"]
        row = {"learner": "reach", "seed": s, "steps": summ["cycles"], "mean_time_s": tr["mean_time_s"],
               "cup_hits": tr["cup_hits"], "reached": sum(t["reached"] for t in tr["trials"] if t["valid"]),
               "valid": tr["valid_postures"], "before_mean_time_s": ev["before"]["mean_time_s"],
               "after_3_contacts_mean_time_s": (ev.get("after_3_contacts") or {}).get("mean_time_s", ""),
               "lead_shoulder_s": leads.get("inversion_lead_shoulder_s") if leads.get("inversion_lead_shoulder_s") is not None else "",
               "lead_elbow_s": leads.get("inversion_lead_elbow_s") if leads.get("inversion_lead_elbow_s") is not None else "",
               "wall_s": round(summ["elapsed_s"], 1), "train_wall_s": round(summ["elapsed_s"] - summ["evaluation_s"], 1),
               "steps_per_s": round(summ["cycles_per_s"], 1)}
        _append(out / "results.csv", RESULT_COLS, row)


def system_file(system):
    from .ssp import system_path
    return system_path(system)


def figure(out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = _read(out / "curve.csv")
    colors = {"reach": "tab:red", "ppo": "tab:blue", "sac": "tab:green"}
    names = {"reach": "paper's actor-critic (ReachLearner FMU, reach train)", "ppo": "PPO (SB3)", "sac": "SAC (SB3)"}
    system = "?"
    if (out / "config.json").exists():
        cfg = json.loads((out / "config.json").read_text())
        system = cfg.get("system", "?")
        sac = cfg.get("sac") or {}
        if sac and (sac.get("train_freq", 1), sac.get("gradient_steps", 1)) != (1, 1):
            names["sac"] += f", train_freq={sac['train_freq']}, gradient_steps={sac['gradient_steps']}"
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for learner in ("reach", "ppo", "sac"):
        by_seed = {}
        for r in rows:
            if r["learner"] == learner and r["step"] != "":
                by_seed.setdefault(r["seed"], []).append((int(r["step"]), float(r["mean_time_s"])))
        for i, (seed, pts) in enumerate(sorted(by_seed.items())):
            pts.sort()
            # reach train evaluates on the grid only before training, after the third contact and
            # after training: its points are not joined (no data between them); its training
            # trials (exploring, moving average of reach's learning_curve.csv) are drawn thin.
            style = "o" if learner == "reach" else "-o"
            ax.plot([p[0] for p in pts], [p[1] for p in pts], style, ms=4, color=colors[learner], alpha=0.8,
                    label=names[learner] + (", 8 x 8 grid evaluations" if learner == "reach" else "") if i == 0 else None)
            lc = out / "reach" / f"seed-{seed}" / "learning_curve.csv"
            if learner == "reach" and lc.exists():
                tr = _read(lc)
                ax.plot([int(r["cycle_end"]) for r in tr], [float(r["smoothed_s"]) for r in tr], "-", lw=0.8,
                        color=colors[learner], alpha=0.45,
                        label="paper's actor-critic, training trials (exploring; moving average)" if i == 0 else None)
    for k, y in (("before", PAPER["before"]), ("trained", PAPER["trained"])):
        ax.axhline(y, color="grey", ls=":", lw=1)
        ax.text(0, y, f" paper {k}: {y} s", va="bottom", fontsize=8, color="grey")
    ax.axhline(6.0, color="black", lw=0.5)
    ax.set_xlabel("training steps (plant cycles of 0.01 s)")
    ax.set_ylabel("mean time to reach, 8 x 8 grid (s; timeout = 6 s)")
    ax.set_ylim(0, 6.3)
    ax.legend(fontsize=8, loc="center right")

    ax.set_title(f"Learning curves on the system {system}, one line per seed")
    fig.tight_layout()
    fig.savefig(out / "curve.png", dpi=120)
    fig.savefig(out / "curve.svg")
    plt.close(fig)


def table(out: Path) -> str:
    """``table.md``: one row per learner and seed, then each learner's mean (± sample standard
    deviation over the seeds)."""
    import statistics as st
    rows = _read(out / "results.csv")
    names = {"reach": "paper's actor-critic", "ppo": "PPO", "sac": "SAC"}
    head = ["learner", "seed", "steps", "time to reach, trained (s)", "before training (s)", "cup hits",
            "reached / valid", "Fig. 8 lead shoulder / elbow (s)", "wall (s)", "training steps/s",
            "env step share of training wall", "env us/step"]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]

    def num(r, k, fmt):
        v = r.get(k, "")
        return "n/a" if v in ("", None) else fmt.format(float(v))

    def lead(r):
        return f"{num(r, 'lead_shoulder_s', '{:.2f}')} / {num(r, 'lead_elbow_s', '{:.2f}')}"

    for learner in ("reach", "ppo", "sac"):
        rs = sorted((r for r in rows if r["learner"] == learner), key=lambda r: int(r["seed"]))
        for r in rs:
            lines.append(f"| {names[learner]} | {r['seed']} | {r['steps']} | {num(r, 'mean_time_s', '{:.3f}')} | "
                         f"{num(r, 'before_mean_time_s', '{:.3f}')} | {r['cup_hits']} | {r['reached']} / {r['valid']} | "
                         f"{lead(r)} | {num(r, 'wall_s', '{:.0f}')} | {num(r, 'steps_per_s', '{:.0f}')} | "
                         f"{num(r, 'env_step_share', '{:.3f}')} | {num(r, 'env_us_per_step', '{:.0f}')} |")
        if not rs:
            continue

        def m(k, fmt="{:.3f}"):
            vals = [float(r[k]) for r in rs if r.get(k, "") not in ("", None)]
            if not vals:
                return "n/a"
            sd = f" ± {fmt.format(st.stdev(vals))}" if len(vals) > 1 else ""
            return fmt.format(st.mean(vals)) + sd

        lines.append(f"| **{names[learner]}, mean** | {len(rs)} seeds | | **{m('mean_time_s')}** | {m('before_mean_time_s')} | "
                     f"{m('cup_hits', '{:.1f}')} | {m('reached', '{:.1f}')} / {m('valid', '{:.0f}')} | "
                     f"{m('lead_shoulder_s', '{:.2f}')} / {m('lead_elbow_s', '{:.2f}')} | {m('wall_s', '{:.0f}')} | "
                     f"{m('steps_per_s', '{:.0f}')} | {m('env_step_share')} | {m('env_us_per_step', '{:.0f}')} |")
    text = "\n".join(lines) + "\n"
    (out / "table.md").write_text(text)
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(prog="reach-gym-baselines", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="runs/baselines")
    ap.add_argument("--algos", default="reach,ppo,sac", help="comma-separated: reach, ppo, sac")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1, help="first seed")
    ap.add_argument("--steps", type=int, default=400_000)
    ap.add_argument("--eval-every", type=int, default=50_000)
    ap.add_argument("--system", default="paper-stated",
                    help="a system name (systems/<name>) or .ssd path; default paper-stated, the paper's world as "
                         "stated, which does not move when systems/paper is recalibrated")
    ap.add_argument("--sac-train-freq", type=int, default=1,
                    help="SAC's train_freq (env steps between updates; SB3 default 1)")
    ap.add_argument("--sac-gradient-steps", type=int, default=1,
                    help="SAC's gradient_steps per update (SB3 default 1)")
    ap.add_argument("--set", action="append", default=[], help="COMPONENT.NAME=VALUE (like reach --set; plant only here)")
    ap.add_argument("--reach", default=None, help="the reach binary (default: target/release/reach)")
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--report-only", action="store_true",
                    help="only redraw curve.png/.svg and table.md from the CSVs in --out")
    a = ap.parse_args(argv)
    if a.report_only:
        figure(Path(a.out))
        print(table(Path(a.out)))
        return
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    out = Path(a.out)
    (out / "models").mkdir(parents=True, exist_ok=True)
    seeds = list(range(a.seed, a.seed + a.seeds))
    algos = [x.strip() for x in a.algos.split(",") if x.strip()]
    done = {(r["learner"], r["seed"]) for r in _read(out / "results.csv")}
    sac_kwargs = {"train_freq": a.sac_train_freq, "gradient_steps": a.sac_gradient_steps}
    (out / "config.json").write_text(json.dumps({"steps": a.steps, "seeds": seeds, "eval_every": a.eval_every,
                                                 "system": a.system, "set": a.set, "algos": algos,
                                                 "sac": sac_kwargs}, indent=1) + "\n")
    if "reach" in algos and not any(l == "reach" for l, _ in done):
        from .ssp import repo_root
        reach_bin = Path(a.reach) if a.reach else repo_root() / "target" / "release" / "reach"
        if a.set:
            sys.exit("--set is not passed to reach train here; run without it")
        reach_runs(reach_bin, seeds, a.steps, a.system, out, a.quiet)
    # Seed-major (PPO seed 1, SAC seed 1, PPO seed 2, ...): an experiment cut short keeps the
    # learners' seed counts balanced.
    for s in seeds:
        for algo in algos:
            if algo == "reach" or (algo, str(s)) in done:
                continue
            rl_run(algo, s, a.steps, a.eval_every, a.system, out, a.set or None, a.quiet,
                   sac_kwargs if algo == "sac" else None)
            figure(out)
            table(out)
    figure(out)
    print(table(out))


if __name__ == "__main__":
    main()
