#!/usr/bin/env bash
# The test command (README "Tests", called by .ci/run): installs the Debian packages a
# fresh machine lacks, builds the FMUs, runs the Rust tests of every crate and the fmpy
# cross-validation in Python.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh test
scripts/setup-python.sh
echo "== cargo fmu"
cargo fmu
export REACH_PYTHON="$PWD/.venv/bin/python"
echo "== cargo test"
cargo test --workspace --quiet
echo "== pytest (fmpy)"
# Two workers (one per core here): the valgrind checks run side by side.
.venv/bin/python -m pytest -q -n auto tests/python
