#!/usr/bin/env bash
# Creates .venv with the pinned Python packages the tests use (fmpy, pytest, numpy,
# scipy, gymnasium) and the repository's own package python/reach_gym (editable, no
# dependencies of its own: the lock file pins them). Idempotent: does nothing when the
# venv already matches the lock file and the package's pyproject.toml.
set -euo pipefail
cd "$(dirname "$0")/.."
lock=tests/python/requirements.lock
stamp=.venv/.installed-lock
want() { cat "$lock" python/reach_gym/pyproject.toml; }
if [ -x .venv/bin/python ] && [ -f "$stamp" ] && cmp -s <(want) "$stamp"; then
  exit 0
fi
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -r "$lock"
.venv/bin/python -m pip install --quiet --no-deps -e python/reach_gym
want > "$stamp"
