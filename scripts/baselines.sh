#!/usr/bin/env bash
# The baselines experiment (docs/baselines.md): PPO and SAC (Stable-Baselines3) on the plant
# FMU through python/reach_gym against `reach train --seeds` on systems/paper-stated (the
# default of --system), 400,000 steps x 3 seeds each, evaluated with the paper's protocol.
# Hours of CPU: runs niced and single-threaded; re-running continues where it stopped
# (finished learner/seed pairs are kept in OUT/results.csv, an unfinished RL run resumes from
# its last checkpoint). Arguments go to `python -m reach_gym.baselines` (--help).
#   scripts/baselines.sh --eval-every 100000 --sac-train-freq 32   # docs/baselines.md's run
#   scripts/baselines.sh                       # the full experiment (SB3 defaults; SAC ~ 7 h here)
#   scripts/baselines.sh --steps 20000 --seeds 1 --out /tmp/bl   # a quick end-to-end check
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv-baselines
req=python/reach_gym/requirements-baselines.txt
if [ ! -x "$venv/bin/python" ] || ! cmp -s "$req" "$venv/.installed-req"; then
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --upgrade pip
  "$venv/bin/python" -m pip install --quiet -r "$req"
  "$venv/bin/python" -m pip install --quiet --no-deps -e python/reach_gym
  cp "$req" "$venv/.installed-req"
fi
[ -x target/release/reach ] || cargo build --release -p reach
[ -f target/fmu/ArmPlant.fmu ] || cargo fmu
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
has_out=0
for a in "$@"; do [ "$a" = "--out" ] && has_out=1; done
if [ "$has_out" = 0 ]; then set -- --out docs/results/baselines "$@"; fi
exec nice -n 19 "$venv/bin/python" -m reach_gym.baselines "$@"
