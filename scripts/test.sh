#!/usr/bin/env bash
# The test command (README, "Quick start"; called by .ci/run): installs the Debian packages a
# fresh machine lacks, builds the FMUs, runs the Rust tests of every crate and the fmpy
# cross-validation in Python.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh test
scripts/setup-python.sh
echo "== cargo fmu, reach"
cargo fmu
cargo build --release --quiet -p reach
export REACH_PYTHON="$PWD/.venv/bin/python"
# Strict mode: a test that needs a tool (Slurm, ...) fails when it is missing instead of
# skipping.
export REACH_STRICT_TESTS=1
echo "== cargo test"
cargo test --workspace --quiet
echo "== pytest (fmpy)"
# Two workers (one per core here): the valgrind checks run side by side.
.venv/bin/python -m pytest -q -n auto tests/python
