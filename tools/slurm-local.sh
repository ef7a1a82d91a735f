#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the Slurm integration test and for trying
# `aniso sweep NAME --slurm --submit` without a real cluster.
#
#   tools/slurm-local.sh start   install (Debian's slurmctld slurmd slurm-client munge) if missing,
#                                write a one-node slurm.conf, start munged, slurmctld and slurmd,
#                                wait until `sinfo` shows the node idle
#   tools/slurm-local.sh stop    stop the three daemons by the pids they recorded
#   tools/slurm-local.sh status  sinfo
#
# Needs root (it writes /etc/slurm/slurm.conf and starts daemons). State, logs and pid files live
# in $ANISO_SLURM_DIR (default /tmp/aniso-slurm). Daemons are stopped by pid, never by name.
set -euo pipefail
state="${ANISO_SLURM_DIR:-/tmp/aniso-slurm}"
conf=/etc/slurm/slurm.conf

install() {
  if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v sbatch >/dev/null \
     && command -v munged >/dev/null; then
    return
  fi
  echo "slurm-local: installing slurmctld slurmd slurm-client munge (Debian packages)" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >&2
  apt-get install -y -qq slurmctld slurmd slurm-client munge >&2
}

write_conf() {
  local host cpus mem
  host="$(hostname -s 2>/dev/null || hostname)"
  cpus="$(nproc)"
  # RealMemory in MB, at most what the machine has (leave some for the OS).
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 8 / 10 ))
  mkdir -p "$state/spool" "$state/ctld" /etc/slurm
  cat > "$conf" <<EOF
# Written by tools/slurm-local.sh: a one-node cluster for aniso's tests.
ClusterName=local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmdSpoolDir=$state/spool
StateSaveLocation=$state/ctld
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

start() {
  install
  if alive "$state/slurmctld.pid" && alive "$state/slurmd.pid" && sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
    echo "slurm-local: already running" >&2
    return
  fi
  write_conf
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge 2>/dev/null || true
  [ -f /etc/munge/munge.key ] || { /usr/sbin/mungekey -c 2>/dev/null || /usr/sbin/create-munge-key -f; }
  if ! alive "$state/munged.pid"; then
    # munged writes its own pid file; point it into our state dir.
    munged --force --pid-file="$state/munged.pid" 2>>"$state/munged.err" \
      || { sudo -u munge munged --force --pid-file="$state/munged.pid"; }
  fi
  for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
  alive "$state/slurmctld.pid" || slurmctld
  alive "$state/slurmd.pid" || slurmd
  for _ in $(seq 120); do
    if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
      echo "slurm-local: $(sinfo -h -o '%P %a %D %t %N' | head -1)" >&2
      return
    fi
    sleep 0.5
  done
  echo "slurm-local: the node did not become idle; see $state/*.log" >&2
  sinfo >&2 || true
  exit 1
}

stop() {
  for d in slurmd slurmctld munged; do
    if alive "$state/$d.pid"; then kill "$(cat "$state/$d.pid")" || true; fi
  done
  echo "slurm-local: stopped" >&2
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) sinfo ;;
  *) echo "usage: tools/slurm-local.sh start|stop|status" >&2; exit 2 ;;
esac
