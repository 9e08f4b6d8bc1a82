#!/usr/bin/env python3
"""The calibration study of objective v3 (docs/calibration.md v3.3), driven by Optuna.

Stage 1 screens worlds without training: Optuna's TPE sampler (ask and tell, a fixed seed)
proposes a batch of settings over every open choice, `reach sweep --screen` measures them
(2 seeds each), and the score of each setting is read back from the sweep's `ranking.csv`
(the screen's key of objective v3 folded into one number by Rust, `claims::judge`; this
script computes nothing of the objective itself). Stage 2 trains the best settings at 4
seeds, stage 3 the best of those at 10 seeds and then at the held-out seeds 11-20; both are
plain `reach sweep` runs of settings listed as `[[points]]`, ranked by `reach sweep --collect`.

    python3 scripts/calibration/study.py stage1 --trials 1000 --out docs/results/study/stage1
    python3 scripts/calibration/study.py stage2 --stage1 docs/results/study/stage1 --top 20 --printed 10 \\
        --out docs/results/study/stage2
    python3 scripts/calibration/study.py stage3 --points docs/results/study/stage2/best.toml --out ...

Every stage resumes: a batch or sweep that finished is read back, not run again. The kept
files of each batch (sweep.toml, sweep.csv, summary.csv, ranking.csv) go to OUT/batches/; the
study itself is Optuna's journal OUT/optuna.jsonl (text), and OUT/trials.csv lists every
trial with its parameters and score. Run folders (the screen.json files) stay in runs/study/.
"""

import argparse
import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# The open choices of the search (docs/calibration.md v3.3). Each entry: (name, kind, args);
# a name starting with "plant." or "learner." is the FMU parameter; "use_*" are switches
# that decide whether the parameter after them departs from the printed protocol.
SPACE = [
    ("plant.cup_x", "float", (-0.25, 0.15, 0.005)),
    ("plant.cup_y", "float", (0.20, 0.40, 0.005)),
    ("plant.cup_radius", "float", (0.025, 0.05, 0.0025)),
    ("plant.handle_radius", "float", (0.015, 0.035, 0.0025)),
    ("plant.handle_angle", "float", (-0.8, 1.2, 0.05)),
    ("plant.hand_scale", "float", (0.8, 1.5, 0.05)),
    ("plant.cup_friction", "float", (0.0, 3.0, 0.1)),
    ("plant.cup_restitution", "float", (0.0, 0.9, 0.05)),
    ("plant.handle_friction", "float", (0.0, 2.0, 0.1)),
    ("plant.handle_restitution", "float", (0.0, 0.9, 0.05)),
    ("plant.contact_frequency", "float", (60.0, 480.0, 20.0)),
    ("use_torque_limit", "bool", None),
    ("plant.muscle_torque_max", "float", (50.0, 400.0, 10.0)),
    ("use_joint_friction", "bool", None),
    ("plant.joint_friction", "float", (0.5, 10.0, 0.5)),
    ("learner.noise_buffer", "int", (0, 3)),
    ("use_eval_noise", "bool", None),
    ("learner.eval_noise_scale", "float", (0.5, 3.0, 0.1)),
    ("plant.gaze_start_x", "float", (-0.15, 0.10, 0.01)),
    ("gaze_start_south", "float", (0.02, 0.20, 0.01)),  # gaze_start_y = cup_y - this (south of the cup)
]

SWITCHED = {
    "plant.muscle_torque_max": "use_torque_limit",
    "plant.joint_friction": "use_joint_friction",
    "learner.eval_noise_scale": "use_eval_noise",
}


def spell(x):
    """A value as --set spells it (floats rounded to their step, no trailing noise)."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    s = f"{x:.4f}".rstrip("0")
    return s + "0" if s.endswith(".") else s


def suggest(trial):
    """The set arguments of one Optuna trial."""
    p = {}
    for name, kind, args in SPACE:
        if kind == "float":
            lo, hi, step = args
            p[name] = trial.suggest_float(name, lo, hi, step=step)
        elif kind == "int":
            p[name] = trial.suggest_int(name, *args)
        else:
            p[name] = trial.suggest_categorical(name, [False, True])
    return set_args(p)


def set_args(p):
    """The `COMPONENT.NAME=VALUE` arguments of a parameter dict (switches applied)."""
    out = []
    for name, _, _ in SPACE:
        if not (name.startswith("plant.") or name.startswith("learner.")):
            continue
        if name in SWITCHED and not p[SWITCHED[name]]:
            continue
        out.append(f"{name}={spell(p[name])}")
    out.append(f"plant.gaze_start_y={spell(round(p['plant.cup_y'] - p['gaze_start_south'], 4))}")
    return out


def label(args):
    """The setting's label as `reach sweep` writes it."""
    return ",".join(args)


def toml_str(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def write_spec(path, points, seeds, seed, mode, cycles=None, system=None):
    lines = [f"seeds = {seeds}", f"seed = {seed}"]
    if cycles is not None:
        lines.append(f"cycles = {cycles}")
    if mode != "train":
        lines.append(f'mode = "{mode}"')
    if system:
        lines.append(f"system = {toml_str(system)}")
    for args in points:
        lines.append("")
        lines.append("[[points]]")
        lines.append("set = [" + ", ".join(toml_str(a) for a in args) + "]")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


def run_sweep(reach, spec, out, threads):
    cmd = [reach, "-q", "sweep", "--spec", str(spec), "--out", str(out)]
    if threads:
        cmd += ["--threads", str(threads)]
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        # a failed run is recorded in sweep.csv; a refused sweep is not
        if not (out / "sweep.csv").is_file():
            sys.exit(f"study.py: {' '.join(cmd)} failed:\n{r.stderr}")
        print(f"study.py: some runs of {out} failed:\n{r.stderr}", file=sys.stderr)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def keep(batch_dir, dest):
    dest.mkdir(parents=True, exist_ok=True)
    for f in ["sweep.toml", "sweep.csv", "summary.csv", "ranking.csv", "sweep.md"]:
        if (batch_dir / f).is_file():
            text = (batch_dir / f).read_text().replace(str(ROOT) + "/", "")
            (dest / f).write_text(text)


def stage1(a):
    import optuna

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = ROOT / "runs" / "study" / out.name
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(out / "optuna.jsonl")))
    sampler = optuna.samplers.TPESampler(seed=a.seed, multivariate=True, constant_liar=True, n_startup_trials=100)
    study = optuna.create_study(
        study_name="v3-screen", storage=storage, sampler=sampler, direction="minimize", load_if_exists=True
    )
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    # trials asked before an interruption and never told: told from their batch if it
    # finished, else failed (a later batch asks anew)
    pending = [t for t in study.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.RUNNING]
    if pending:
        for t in pending:
            b = t.user_attrs.get("batch")
            told = False
            if b is not None and (runs / f"batch-{b:03d}" / "ranking.csv").is_file():
                told = tell_batch(study, [t.number], runs / f"batch-{b:03d}", out, b)
            if not told:
                study.tell(t.number, state=optuna.trial.TrialState.FAIL)
    batch = max([t.user_attrs.get("batch", -1) for t in study.trials] + [-1]) + 1
    while True:
        done = len([t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE])
        if done >= a.trials:
            break
        n = min(a.batch, a.trials - done)
        trials = [study.ask() for _ in range(n)]
        points = []
        for t in trials:
            args = suggest(t)
            t.set_user_attr("batch", batch)
            t.set_user_attr("set", args)
            points.append(args)
        d = runs / f"batch-{batch:03d}"
        write_spec(d.parent / f"batch-{batch:03d}.toml", points, a.seeds, 1, "screen")
        run_sweep(a.reach, d.parent / f"batch-{batch:03d}.toml", d, a.threads)
        tell_batch(study, [t.number for t in trials], d, out, batch)
        best = study.best_trial
        print(f"batch {batch}: {done + n} of {a.trials} trials; best score {best.value:.3f} (trial {best.number})", flush=True)
        batch += 1
    write_trials(study, out)


def recollect(a):
    """Collect every batch of stage 1 again with this reach (new measures of the same runs)
    and rewrite OUT/trials.csv."""
    import optuna

    out = Path(a.out)
    runs = ROOT / "runs" / "study" / out.name
    for d in sorted(runs.glob("batch-*")):
        if d.is_dir():
            r = subprocess.run([a.reach, "-q", "sweep", "--collect", str(d)], cwd=ROOT, capture_output=True, text=True)
            if not (d / "ranking.csv").is_file():
                sys.exit(f"study.py: collecting {d} failed:\n{r.stderr}")
            keep(d, out / "batches" / d.name)
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(out / "optuna.jsonl")))
    write_trials(optuna.load_study(study_name="v3-screen", storage=storage), out)


def tell_batch(study, numbers, d, out, batch):
    """Tell the trials `numbers` their scores from the batch's ranking.csv (a setting that
    failed, or is missing, is a failed trial); keep the batch's files."""
    import optuna

    ranking = {r["setting"]: r for r in read_csv(d / "ranking.csv")}
    for k in numbers:
        r = ranking.get(label(study.trials[k].user_attrs["set"]))
        if r is None:
            study.tell(k, state=optuna.trial.TrialState.FAIL)
        else:
            study.tell(k, float(r["score"]))
    keep(d, out / "batches" / f"batch-{batch:03d}")
    return True


def write_trials(study, out):
    """OUT/trials.csv: every finished trial, best first, with its parameters, its ranking
    row and its means over the seeds (joined by the setting's label from the kept batches)."""
    import optuna

    rank, means = {}, {}
    for b in sorted((out / "batches").glob("batch-*")):
        for r in read_csv(b / "ranking.csv"):
            rank[r["setting"]] = r
        for r in read_csv(b / "summary.csv"):
            means[r["setting"]] = {k[: -len("_mean")]: v for k, v in r.items() if k.endswith("_mean")}
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    done.sort(key=lambda t: t.value)
    rank_keys = [k for k in next(iter(rank.values()), {}) if k not in ("rank", "setting", "score")]
    mean_keys = list(next(iter(means.values()), {}))
    names = [n for n, _, _ in SPACE]
    with open(out / "trials.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["number", "batch", "score"] + names + rank_keys + mean_keys + ["set"])
        for t in done:
            lab = label(t.user_attrs["set"])
            r, m = rank.get(lab, {}), means.get(lab, {})
            w.writerow(
                [t.number, t.user_attrs.get("batch"), t.value]
                + [t.params.get(n, "") for n in names]
                + [r.get(k, "") for k in rank_keys]
                + [m.get(k, "") for k in mean_keys]
                + [" ".join(t.user_attrs["set"])]
            )
    print(f"{len(done)} trials in {out / 'trials.csv'}")


def best_points(stage1_dir, top, printed, testable, fig8=0):
    """The `top` best settings of stage 1 by the screen's score; then the `printed` best of
    the rest with no departure from the printed protocol; then the `testable` best of the
    rest with at least 8 need-curve starts (where learned detours can be tested: C2d); then
    the `fig8` best of the rest where 90/90 deg needs a curve and C2 is predicted to hold (a
    straight joint-space reach from 90/90 deg turns no EP: Fig. 8's inversions need a curve)."""
    rows = read_csv(Path(stage1_dir) / "trials.csv")
    rows.sort(key=lambda r: float(r["score"]))
    chosen, seen = [], set()

    def take(n, ok):
        k = 0
        for r in rows:
            if k >= n:
                break
            if r["set"] not in seen and ok(r):
                chosen.append(r)
                seen.add(r["set"])
                k += 1

    take(top, lambda r: True)
    take(printed, lambda r: not r.get("departures"))
    take(testable, lambda r: float(r.get("need_curve_starts") or 0) >= 8)
    take(fig8, lambda r: r.get("needs_curve_9090") == "1" and r.get("C2 predicted") == "1" and r.get("C1") == "1")
    return [r["set"].split(" ") for r in chosen]


def stage2(a):
    points = best_points(a.stage1, a.top, a.printed, a.testable, a.fig8)
    if a.skip:
        # settings a previous stage-2 sweep ran already (its sweep.toml's points)
        import tomllib

        done = [p["set"] for p in tomllib.loads(Path(a.skip).read_text()).get("points", [])]
        points = [p for p in points if p not in done]
    out = Path(a.out)
    spec = out / "stage2.toml"
    write_spec(spec, points, a.seeds, a.seed, "train")
    run = ROOT / "runs" / "study" / out.name
    run_sweep(a.reach, spec, run, a.threads)
    keep(run, out)
    print(f"{len(points)} settings x {a.seeds} seeds: {out / 'sweep.md'}")


def stage3(a):
    import tomllib

    points = [p["set"] for p in tomllib.loads(Path(a.points).read_text())["points"]]
    out = Path(a.out)
    spec = out / "stage3.toml"
    write_spec(spec, points, a.seeds, a.seed, "train")
    run = ROOT / "runs" / "study" / out.name
    run_sweep(a.reach, spec, run, a.threads)
    keep(run, out)
    print(f"{len(points)} settings x {a.seeds} seeds from seed {a.seed}: {out / 'sweep.md'}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="stage", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--out", required=True, help="the stage's folder (kept in the repository)")
    common.add_argument("--reach", default=str(ROOT / "target" / "release" / "reach"), help="the reach binary")
    common.add_argument("--threads", type=int, default=0, help="runs at a time (0: one per core)")
    s1 = sub.add_parser("stage1", parents=[common], help="screen worlds with Optuna")
    s1.add_argument("--trials", type=int, default=1000)
    s1.add_argument("--batch", type=int, default=20, help="settings per reach sweep")
    s1.add_argument("--seeds", type=int, default=2, help="screened seeds per setting")
    s1.add_argument("--seed", type=int, default=1, help="the sampler's seed")
    sub.add_parser("recollect", parents=[common], help="collect stage 1's batches again, rewrite trials.csv")
    s2 = sub.add_parser("stage2", parents=[common], help="train the best of stage 1")
    s2.add_argument("--stage1", required=True)
    s2.add_argument("--top", type=int, default=20)
    s2.add_argument("--printed", type=int, default=10, help="and the best settings without a departure")
    s2.add_argument("--testable", type=int, default=10, help="and the best with at least 8 need-curve starts")
    s2.add_argument("--fig8", type=int, default=0, help="and the best where 90/90 deg needs a curve")
    s2.add_argument("--skip", help="a sweep.toml whose points are left out (run before)")
    s2.add_argument("--seeds", type=int, default=4)
    s2.add_argument("--seed", type=int, default=1)
    s3 = sub.add_parser("stage3", parents=[common], help="train listed settings (a TOML of [[points]])")
    s3.add_argument("--points", required=True)
    s3.add_argument("--seeds", type=int, default=10)
    s3.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    if not os.path.isfile(a.reach):
        sys.exit(f"study.py: no reach binary at {a.reach} (cargo build --release -p reach)")
    {"stage1": stage1, "recollect": recollect, "stage2": stage2, "stage3": stage3}[a.stage](a)


if __name__ == "__main__":
    main()
