#!/usr/bin/env python3
"""The detour experiment's second half (docs/calibration.md v3.4): do learned detours survive
the paper's reward? Every trained run of a sweep is continued with `reach train
--init-learner` for CYCLES more cycles at a fixed ability (0.9: past the paper's schedule) with
the paper's reward (`plant.cup_contact_reward=0`) and its other settings unchanged, saving the
learner every CYCLES/8 cycles; `reach dynamics` then measures each saved learner (the 64-start
evaluation at A = 0.9 with its learned detours, the critic's value, the actor's EP_d spread).

    python3 scripts/calibration/detour.py runs/sweeps/v3-detour-penalty --out docs/results/detour/continue

writes OUT/continue.csv (one row per run and saved learner) and keeps each continuation's
dynamics.csv and dynamics.png under OUT/<setting>/seed-<s>/. Resumes: a continuation with a
dynamics.csv is not run again. Two runs at a time (--jobs).
"""

import argparse
import csv
import json
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def runs_of(sweep):
    """(setting folder name, seed, run folder) of every finished run of a sweep."""
    out = []
    for rec in sorted(Path(sweep).glob("**/sweep-run.json")):
        d = rec.parent
        if json.loads(rec.read_text()).get("status") != "ok" or not (d / "learner_state.bin").is_file():
            continue
        setting = d.parent.name if d.parent != Path(sweep) else "base"
        out.append((setting, int(d.name.split("-")[1]), d))
    return out


def continue_one(reach, run, dest, cycles, ability):
    cfg = json.loads((run / "run.json").read_text())["config"]
    if (dest / "dynamics.csv").is_file():
        return dest
    if dest.exists():
        shutil.rmtree(dest)
    cmd = [reach, "-q", "train", "--no-report", "--out", str(dest), "--cycles", str(cycles), "--seed", str(cfg["seed"])]
    cmd += ["--init-learner", str(run / "learner_state.bin"), "--ability-start", str(ability), "--ability-end", str(ability)]
    cmd += ["--snapshot-every", str(cycles // 8)]
    if cfg.get("system"):
        cmd += ["--system", cfg["system"]]
    for s in cfg.get("set", []):
        cmd += ["--set", s]
    cmd += ["--set", "plant.cup_contact_reward=0"]
    for c in [cmd, [reach, "-q", "dynamics", str(dest)]]:
        r = subprocess.run(c, cwd=ROOT, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"detour.py: {' '.join(c)} failed:\n{r.stderr}")
    return dest


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep", help="a finished training sweep folder (its run folders with learner_state.bin)")
    ap.add_argument("--out", required=True, help="where continue.csv and the dynamics go (kept)")
    ap.add_argument("--cycles", type=int, default=400_000)
    ap.add_argument("--ability", type=float, default=0.9)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--reach", default=str(ROOT / "target" / "release" / "reach"))
    a = ap.parse_args()
    out = Path(a.out)
    work = ROOT / "runs" / "detour" / out.name
    runs = runs_of(a.sweep)
    if not runs:
        sys.exit(f"detour.py: {a.sweep} has no finished run with learner_state.bin")
    with ThreadPoolExecutor(a.jobs) as pool:
        done = list(
            pool.map(lambda r: continue_one(a.reach, r[2], work / r[0] / f"seed-{r[1]}", a.cycles, a.ability), runs)
        )
    rows = []
    for (setting, seed, _), d in zip(runs, done):
        keep = out / setting / f"seed-{seed}"
        keep.mkdir(parents=True, exist_ok=True)
        for f in ["dynamics.csv", "dynamics.png", "dynamics.svg"]:
            shutil.copy(d / f, keep / f)
        for r in csv.DictReader(open(d / "dynamics.csv")):
            rows.append({"setting": setting, "seed": seed, **r})
    with open(out / "continue.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    print(f"{len(runs)} continuations, {len(rows)} saved learners: {out / 'continue.csv'}")


if __name__ == "__main__":
    main()
