#!/usr/bin/env bash
# Installs the Debian packages a fresh machine lacks (apt-get, with sudo when not root).
#   scripts/install-deps.sh build   libclang-dev (the fmi crate's fmi-sys runs bindgen)
#   scripts/install-deps.sh test    that, plus python3-venv (.venv), valgrind and gcc
#                                   (the memory check's C host), and Slurm with munge
#                                   (slurmctld, slurmd, slurm-client: the sweep's Slurm
#                                   test starts a single-node cluster of its own)
# Does nothing when everything is present.
set -euo pipefail
need=()
dpkg -s libclang-dev >/dev/null 2>&1 || need+=(libclang-dev)
if [ "${1:-build}" = "test" ]; then
  python3 -c "import venv, ensurepip" >/dev/null 2>&1 || need+=(python3-venv)
  command -v valgrind >/dev/null 2>&1 || need+=(valgrind)
  command -v gcc >/dev/null 2>&1 || need+=(gcc)
  for p in slurmctld slurmd slurm-client munge; do
    dpkg -s "$p" >/dev/null 2>&1 || need+=("$p")
  done
fi
if [ ${#need[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}"
fi
