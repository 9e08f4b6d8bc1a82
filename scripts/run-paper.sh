#!/usr/bin/env bash
# The main job: the paper's experiment (400,000 training cycles, three evaluations) on the
# default system (ArmPlant.fmu + ReachLearner.fmu, the open choices calibrated as
# docs/calibration.md says; add --system systems/paper-stated/SystemStructure.ssd for the
# paper's stated values only). Installs libclang-dev if missing
# (the fmi crate's bindgen needs it), builds the FMUs and `reach`, and runs
# `reach train`. Extra arguments go to `reach train` (e.g. --cycles 50000 --seed 2).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh build
cargo fmu
cargo build --release -p reach --quiet
# Results go to runs/train-<UTC time>/ (or $REACH_OUT); the last line printed is the report.
if [ -n "${REACH_OUT:-}" ]; then
  exec target/release/reach train --out "$REACH_OUT" "$@"
fi
exec target/release/reach train "$@"
