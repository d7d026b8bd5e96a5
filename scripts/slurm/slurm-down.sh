#!/usr/bin/env bash
# Stop the single-node Slurm that scripts/slurm/slurm-up.sh started in DIR: cancel its jobs, then
# stop slurmd, slurmctld and munged by the PIDs in DIR/run/*.pid (TERM, then KILL after 10 s).
# Safe to call twice, or after a partial start. Never kills by name.
#
# Usage: scripts/slurm/slurm-down.sh DIR        (DIR is kept; remove it yourself)
set -uo pipefail
me=slurm-down
[ $# -eq 1 ] || { echo "usage: $me DIR" >&2; exit 2; }
dir=$1
[ -d "$dir" ] || { echo "$me: no folder $dir (nothing to stop)" >&2; exit 0; }
export PATH=$PATH:/usr/sbin:/sbin

# A pid from our pid file is ours only while it is alive, not a zombie, and runs the expected
# program (guards against a recycled pid).
alive() {  # pid program
  local st
  [ -r "/proc/$1/stat" ] || return 1
  st=$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null) || return 1
  [ "$st" != Z ] && [ "$st" != X ] || return 1
  tr '\0' ' ' <"/proc/$1/cmdline" 2>/dev/null | grep -q "$2"
}

stop() {  # name pidfile
  local pid
  [ -s "$2" ] || return 0
  pid=$(cat "$2")
  [[ "$pid" =~ ^[0-9]+$ ]] || return 0
  alive "$pid" "$1" || { rm -f "$2"; return 0; }
  kill -TERM "$pid" 2>/dev/null
  for _ in $(seq 100); do alive "$pid" "$1" || { rm -f "$2"; return 0; }; sleep 0.1; done
  echo "$me: $1 ($pid) ignored TERM for 10 s; KILL" >&2
  kill -KILL "$pid" 2>/dev/null
  for _ in $(seq 50); do alive "$pid" "$1" || { rm -f "$2"; return 0; }; sleep 0.1; done
  echo "$me: $1 ($pid) still alive" >&2
  return 1
}

rc=0
if [ -f "$dir/slurm.conf" ] && alive "$(cat "$dir/run/slurmctld.pid" 2>/dev/null || echo x)" slurmctld; then
  export SLURM_CONF=$dir/slurm.conf
  # Cancel whatever still runs, so no slurmstepd outlives slurmd.
  if [ -n "$(squeue -h -o %i 2>/dev/null)" ]; then
    scancel --full --quiet $(squeue -h -o %i) 2>/dev/null || true
    for _ in $(seq 150); do [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break; sleep 0.1; done
  fi
fi
stop slurmd "$dir/run/slurmd.pid" || rc=1
stop slurmctld "$dir/run/slurmctld.pid" || rc=1
stop munged "$dir/run/munged.pid" || rc=1
[ $rc -eq 0 ] && echo "$me: stopped the Slurm of $dir" >&2
exit $rc
