#!/bin/bash
# One calibration probe (docs/calibration.md): N seeds of the full protocol with parameter
# overrides, two at a time, niced; appends one summary line to probes.log.
#
#   scripts/calibration/probe.sh NAME NSEEDS SEED0 [component.name=value ...]
#
# Runs from the repository root with target/release/reach and the FMUs of target/fmu
# (REACH, PLANT, LEARNER override them); writes runs/calibration/NAME/.
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
name=$1; n=$2; s0=$3; shift 3
REACH=${REACH:-$root/target/release/reach}
PLANT=${PLANT:-$root/target/fmu/ArmPlant.fmu}
LEARNER=${LEARNER:-$root/target/fmu/ReachLearner.fmu}
out=$root/runs/calibration
mkdir -p "$out"
sets=()
for a in "$@"; do sets+=(--set "$a"); done
start=$(date +%s)
nice -n 15 "$REACH" train --seeds "$n" --seed "$s0" --threads 2 --no-report --quiet \
  --plant "$PLANT" --learner "$LEARNER" "${sets[@]}" --out "$out/$name" > "$out/$name.log" 2>&1
rc=$?
end=$(date +%s)
python3 "$here/summarize.py" "$out/$name" "$*" $((end - start)) $rc >> "$out/probes.log"
tail -1 "$out/probes.log"
