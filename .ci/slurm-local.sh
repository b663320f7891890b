#!/usr/bin/env bash
# A single-node Slurm cluster for the end-to-end sweep test.
#   start: installs slurm-wlm and munge from Debian's packages when missing (needs root), writes
#          a slurm.conf naming this host, its cores and memory under a state directory, starts
#          munged, slurmctld and slurmd, and waits until sinfo shows the node idle.
#   stop:  stops exactly the processes start started (by their pid files).
# Clients need SLURM_CONF: `source "$STATE/env"` after start. Exit 3: cannot run here (not root).
set -euo pipefail
STATE=${RIDELAB_SLURM_STATE:-/tmp/ridelab-slurm}
say() { echo "slurm-local: $*"; }

stop() {
  for name in slurmd slurmctld munged; do
    pidfile="$STATE/run/$name.pid"
    [ -f "$pidfile" ] || continue
    pid=$(cat "$pidfile")
    if kill "$pid" 2>/dev/null; then
      for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
      say "stopped $name ($pid)"
    fi
    rm -f "$pidfile"
  done
}

start() {
  if [ "$(id -u)" != 0 ]; then say "needs root (to install and run the daemons)"; exit 3; fi
  if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q slurm-wlm munge >/dev/null 2>&1 \
      || { apt-get update -q >/dev/null && apt-get install -y -q slurm-wlm munge >/dev/null; }
  fi
  stop # a previous run's daemons, if any
  rm -rf "$STATE"
  mkdir -p "$STATE"/{run,log,spool,state,munge}
  chmod 700 "$STATE/munge"
  host=$(hostname -s)
  cpus=$(nproc)
  mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 256 ))
  dd if=/dev/urandom of="$STATE/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$STATE/munge/munge.key"
  munged --force --key-file="$STATE/munge/munge.key" --socket="$STATE/munge/munge.socket" \
    --pid-file="$STATE/run/munged.pid" --log-file="$STATE/log/munged.log" \
    --seed-file="$STATE/munge/seed"
  cat > "$STATE/slurm.conf" <<CONF
ClusterName=ridelab-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$STATE/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$STATE/state
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/run/slurmctld.pid
SlurmdPidFile=$STATE/run/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
SlurmctldPort=16817
SlurmdPort=16818
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  echo "export SLURM_CONF=$STATE/slurm.conf" > "$STATE/env"
  export SLURM_CONF="$STATE/slurm.conf"
  slurmctld -f "$SLURM_CONF"
  slurmd -f "$SLURM_CONF"
  for _ in $(seq 1 120); do
    state=$(sinfo -h -o %T 2>/dev/null | head -1 || true)
    if [ "$state" = idle ]; then say "node $host idle ($cpus CPUs, $mem_mb MB); source $STATE/env"; return 0; fi
    sleep 0.5
  done
  say "the node did not come up (state '${state:-none}'); logs in $STATE/log"
  tail -5 "$STATE"/log/*.log || true
  stop
  exit 1
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) echo "usage: $0 start|stop"; exit 64 ;;
esac
