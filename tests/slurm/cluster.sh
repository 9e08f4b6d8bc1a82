#!/usr/bin/env bash
# A single-node Slurm cluster for the tests, in a folder of its own:
#   tests/slurm/cluster.sh start DIR   write DIR/slurm.conf, start munged (if not running),
#                                      slurmctld and slurmd; wait until the node is idle
#   tests/slurm/cluster.sh stop DIR    stop the daemons it started (by their pid files)
# Then `SLURM_CONF=DIR/slurm.conf sbatch ...`. Needs root (SlurmUser=root) and Debian's
# slurmctld, slurmd, slurm-client and munge (scripts/install-deps.sh test).
set -euo pipefail
cmd=${1:?start|stop}
dir=$(realpath -m "${2:?DIR}")
export SLURM_CONF="$dir/slurm.conf"

stop_pid() {
  local f=$1
  if [ -f "$f" ]; then
    local p; p=$(cat "$f")
    kill "$p" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
    rm -f "$f"
  fi
}

case "$cmd" in
start)
  [ "$(id -u)" -eq 0 ] || { echo "cluster.sh: the Slurm daemons need root here (SlurmUser=root)" >&2; exit 77; }
  for b in slurmctld slurmd sbatch sinfo munged; do
    command -v "$b" >/dev/null || { echo "cluster.sh: $b is not installed (scripts/install-deps.sh test)" >&2; exit 78; }
  done
  mkdir -p "$dir/state" "$dir/spool"
  host=$(hostname -s)
  # Ports derived from the folder, so that two clusters do not collide.
  base=$(( 20000 + $(printf '%s' "$dir" | cksum | cut -d' ' -f1) % 20000 ))
  cat > "$SLURM_CONF" <<CONF
ClusterName=reachtest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$base
SlurmdPort=$((base + 1))
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
SlurmdTimeout=60
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  if ! pgrep -x munged >/dev/null; then
    mkdir -p /run/munge && chown munge: /run/munge
    runuser -u munge -- munged
    touch "$dir/started-munged"
  fi
  slurmctld
  slurmd
  for _ in $(seq 300); do
    state=$(sinfo -h -o %t 2>/dev/null | head -1 || true)
    [ "$state" = "idle" ] && { echo "cluster.sh: node $host idle"; exit 0; }
    sleep 0.2
  done
  echo "cluster.sh: the node did not become idle (state '${state:-}'); logs in $dir" >&2
  tail -5 "$dir"/slurmctld.log "$dir"/slurmd.log >&2 || true
  exit 1
  ;;
stop)
  stop_pid "$dir/slurmd.pid"
  stop_pid "$dir/slurmctld.pid"
  if [ -f "$dir/started-munged" ]; then
    stop_pid /run/munge/munged.pid
    rm -f "$dir/started-munged"
  fi
  ;;
*)
  echo "usage: cluster.sh start|stop DIR" >&2; exit 2 ;;
esac
