#!/usr/bin/env bash
# Keep what a sweep measured in the repository (docs/results/sweeps/<name>/): its tables
# (sweep.toml, sweep.csv, summary.csv, sweep.md, and places.* when the runs evaluate cup places),
# each setting's settings.json and world.json, and each run's run.json, summary.json, eval.json,
# sweep-run.json and places.json; not the learner states,
# checkpoints and trajectories (3-4 MB each). Absolute paths are rewritten relative to the
# checkout's root. `reach sweep --collect` on the kept folder
# rebuilds sweep.md from these files.
#   scripts/calibration/keep_sweep.sh runs/sweeps/v2-b-place [docs/results/sweeps]
set -euo pipefail
src=${1:?usage: keep_sweep.sh SWEEP_DIR [DEST_PARENT]}
dest=${2:-docs/results/sweeps}/$(basename "$src")
[ -f "$src/sweep.csv" ] || { echo "keep_sweep.sh: $src has no sweep.csv (run or collect the sweep first)" >&2; exit 1; }
mkdir -p "$dest"
cp "$src"/sweep.toml "$src"/sweep.csv "$src"/summary.csv "$src"/sweep.md "$dest"/
# the evaluation over cup places, when the runs have one (docs/generalization.md)
for f in places.csv places_summary.csv places.md places.png; do
  if [ -f "$src/$f" ]; then cp "$src/$f" "$dest/"; fi
done
(cd "$src" && find runs \( -name settings.json -o -name world.json -o -name run.json -o -name summary.json \
    -o -name eval.json -o -name sweep-run.json -o -name places.json \) -print0) |
  while IFS= read -r -d '' f; do mkdir -p "$dest/$(dirname "$f")"; cp "$src/$f" "$dest/$f"; done
# Paths of this machine become paths relative to the checkout's root.
python3 - "$dest" "$(git rev-parse --show-toplevel)" <<'PY'
import os, re, sys
dest, root = sys.argv[1], sys.argv[2]
pat = re.compile(re.escape(root) + r"/[^\"\n]*")
for d, _, files in os.walk(dest):
    for f in files:
        p = os.path.join(d, f)
        try:
            s = open(p).read()
        except UnicodeDecodeError:  # a figure: no paths in it
            continue
        t = pat.sub(lambda m: os.path.relpath(os.path.normpath(m.group(0)), root), s)
        if t != s:
            open(p, "w").write(t)
PY
echo "kept $(find "$dest" -type f | wc -l) files in $dest ($(du -sh "$dest" | cut -f1))"
