#!/usr/bin/env bash
# Creates .venv with the pinned Python packages the tests use (fmpy, pytest, numpy,
# scipy). Idempotent: does nothing when the venv already matches the lock file.
set -euo pipefail
cd "$(dirname "$0")/.."
lock=tests/python/requirements.lock
stamp=.venv/.installed-lock
if [ -x .venv/bin/python ] && [ -f "$stamp" ] && cmp -s "$lock" "$stamp"; then
  exit 0
fi
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -r "$lock"
cp "$lock" "$stamp"
