#!/usr/bin/env bash
# Mutation testing (docs/reliability.md, "Mutation testing"): cargo-mutants, pinned, over the export layer, the
# learner, the checksum crate and the SSP parser, one crate at a time, each with its own
# tests (the tool's default scope). Not part of CI: it takes tens of minutes.
#
#   scripts/mutants.sh                       # the four crates
#   scripts/mutants.sh ssp state-checksum    # some of them
#   scripts/mutants.sh ssp -- --file orchestrator/ssp/src/read.rs   # extra cargo-mutants args
#
# Exclusions (each with its reason) are in .cargo/mutants.toml. Results:
# target/mutants/CRATE/mutants.out/ (caught.txt, missed.txt, timeout.txt, unviable.txt), and
# one summary line per crate. MUTANTS_JOBS (default 1) builds that many mutants at once.
set -euo pipefail
cd "$(dirname "$0")/.."

VERSION=27.1.0
if ! cargo mutants --version 2>/dev/null | grep -qx "cargo-mutants $VERSION"; then
    echo "== installing cargo-mutants $VERSION"
    cargo install --locked cargo-mutants --version "$VERSION"
fi

crates=()
extra=()
while [ $# -gt 0 ]; do
    if [ "$1" = "--" ]; then
        shift
        extra=("$@")
        break
    fi
    crates+=("$1")
    shift
done
[ ${#crates[@]} -gt 0 ] || crates=(state-checksum ssp reach-learner fmi-export-layer)

# Lines of a result file (0 if it is missing or empty).
count() { if [ -f "$1" ]; then grep -c . "$1" || true; else echo 0; fi; }

summary=()
status=0
for c in "${crates[@]}"; do
    out="target/mutants/$c"
    mkdir -p "$out"
    echo "== cargo mutants -p $c"
    start=$(date +%s)
    # Exit codes: 0 all caught, 2 some missed, 3 some timed out; anything else is a failure
    # of the run itself (4: the unmutated tree's tests fail).
    rc=0
    nice -n 10 cargo mutants -p "$c" -j "${MUTANTS_JOBS:-1}" --output "$out" ${extra[@]+"${extra[@]}"} || rc=$?
    wall=$(( $(date +%s) - start ))
    case $rc in 0|2|3) ;; *) echo "cargo mutants -p $c failed (exit $rc)"; status=1 ;; esac
    [ $rc = 0 ] || [ $status = 1 ] || status=2
    d="$out/mutants.out"
    caught=$(count "$d/caught.txt"); missed=$(count "$d/missed.txt")
    timeout=$(count "$d/timeout.txt"); unviable=$(count "$d/unviable.txt")
    total=$(( caught + missed + timeout + unviable ))
    viable=$(( caught + missed + timeout ))
    pct=$( [ $viable -gt 0 ] && echo "$(( 1000 * caught / viable / 10 )).$(( 1000 * caught / viable % 10 ))" || echo "-" )
    summary+=("$(printf '%-18s mutants %4d  caught %4d  missed %3d  unviable %3d  timeouts %2d  caught/viable %5s %%  wall %5d s' \
        "$c" "$total" "$caught" "$missed" "$unviable" "$timeout" "$pct" "$wall")")
done
echo "== summary"
printf '%s\n' "${summary[@]}"
for c in "${crates[@]}"; do
    if [ -s "target/mutants/$c/mutants.out/missed.txt" ]; then
        echo "-- missed in $c:"
        cat "target/mutants/$c/mutants.out/missed.txt"
    fi
done
exit $status
