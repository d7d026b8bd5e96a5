#!/usr/bin/env bash
# Start a real single-node Slurm (munged + slurmctld + slurmd) as root, without systemd, with all
# state, spool, pid, log, key and socket files in one folder; wait until the node is idle.
#
# Usage: scripts/slurm/slurm-up.sh [--no-install] DIR
#   DIR must not exist or be empty; it is created (mode 0755). Every folder above DIR must be
#   world-executable (munge refuses a socket below a 0700 folder: "Socket is inaccessible").
#   On success prints the line to eval:  export SLURM_CONF=DIR/slurm.conf
#   and writes the same into DIR/env.sh. Stop everything with: scripts/slurm/slurm-down.sh DIR
#
# Installs when missing (Debian, as root, non-interactive): munge slurmctld slurmd slurm-client
# (Slurm 22.05 on bookworm, ~5 MB). If the install starts systemd services (hosts where systemd
# runs), the ones this script just installed are stopped again; in any case this cluster uses
# free TCP ports of its own (never 6817/6818) and its own munge key and socket, so it never talks
# to a system Slurm or munge.
#
# Exit codes: 0 up; 77 this machine cannot run it (not root, not Debian, apt unavailable or the
# install failed): the reason is printed; 1 a daemon did not start (logs are printed, and every
# daemon already started is stopped again).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
me=slurm-up
install=1
while [ $# -gt 0 ]; do
  case "$1" in
    --no-install) install=0; shift ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "$me: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ $# -eq 1 ] || { echo "usage: $me [--no-install] DIR" >&2; exit 2; }
dir=$1

cannot() { echo "$me: cannot run Slurm here: $*" >&2; exit 77; }

# ---- preconditions and packages -------------------------------------------------------------
[ "$(id -u)" -eq 0 ] || cannot "not root (slurmd must run as root)"
pkgs=(munge slurmctld slurmd slurm-client)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  [ -r /etc/debian_version ] || cannot "not Debian; install ${missing[*]} by hand"
  command -v apt-get >/dev/null || cannot "apt-get unavailable; install ${missing[*]} by hand"
  [ $install -eq 1 ] || cannot "missing packages ${missing[*]} (and --no-install)"
  echo "$me: installing ${missing[*]} (apt-get, non-interactive)" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get -o DPkg::Lock::Timeout=300 update -qq </dev/null >&2 \
    || cannot "apt-get update failed"
  apt-get -o DPkg::Lock::Timeout=300 install -y -qq --no-install-recommends "${missing[@]}" \
    </dev/null >&2 || cannot "apt-get install ${missing[*]} failed"
  # Where systemd runs, the postinst scripts start the services we just installed (they would
  # fail without a slurm.conf, but munge would run): stop and disable exactly those.
  if [ -d /run/systemd/system ] && command -v systemctl >/dev/null; then
    for p in "${missing[@]}"; do
      case "$p" in munge|slurmctld|slurmd)
        systemctl stop "$p" >/dev/null 2>&1 || true
        systemctl disable "$p" >/dev/null 2>&1 || true ;;
      esac
    done
  fi
fi
for c in munged munge unmunge slurmctld slurmd sinfo scontrol squeue sbatch srun; do
  command -v "$c" >/dev/null || PATH=$PATH:/usr/sbin:/sbin
  command -v "$c" >/dev/null || cannot "$c not found after install"
done

# ---- the folder -------------------------------------------------------------------------------
if [ -e "$dir" ] && [ -n "$(ls -A "$dir" 2>/dev/null)" ]; then
  echo "$me: $dir exists and is not empty" >&2; exit 2
fi
mkdir -p "$dir"
dir=$(cd "$dir" && pwd -P)
chmod 0755 "$dir"
p=$dir
while [ "$p" != / ]; do
  p=$(dirname "$p")
  perm=$(stat -c %A "$p")
  [ "${perm:9:1}" = x ] || [ "${perm:9:1}" = t ] || {
    echo "$me: $p is not world-executable (munge needs it for its socket); choose another DIR" >&2
    exit 2; }
done
mkdir -p "$dir"/{munge,state,spool,run,log}
chmod 0755 "$dir"/{munge,state,spool,run,log}  # munged wants its socket folder world-executable

# From here on, a failure stops whatever was started.
started=0
on_exit() {
  rc=$?
  if [ $rc -ne 0 ] && [ $started -eq 1 ]; then
    echo "$me: start failed; logs follow, then every daemon started is stopped" >&2
    for f in "$dir"/log/*.log "$dir"/munge/munged.log; do
      [ -f "$f" ] && { echo "---- $f" >&2; tail -n 30 "$f" >&2; }
    done
    "$here/slurm-down.sh" "$dir" >&2 || true
  fi
  exit $rc
}
trap on_exit EXIT
trap 'exit 130' INT TERM

# Two free TCP ports of our own (never the defaults 6817/6818, which a system Slurm may hold).
read -r ctld_port slurmd_port < <(python3 - <<'EOF' 2>/dev/null || echo "$((20000 + RANDOM % 20000)) $((40000 + RANDOM % 20000))"
import socket
socks = []
for _ in range(2):
    s = socket.socket(); s.bind(("127.0.0.1", 0)); socks.append(s)
print(*[s.getsockname()[1] for s in socks])
EOF
)
node=$(hostname -s)
cpus=$(nproc)

# ---- munged -----------------------------------------------------------------------------------
started=1
mungekey --create --keyfile="$dir/munge/munge.key" --force >/dev/null 2>&1 \
  || dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$dir/munge/munge.key"
sock=$dir/munge/munge.socket
munged --key-file="$dir/munge/munge.key" --socket="$sock" \
       --pid-file="$dir/run/munged.pid" --log-file="$dir/munge/munged.log" \
       --seed-file="$dir/munge/munged.seed" </dev/null
for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.1; done
[ -S "$sock" ] || { echo "$me: munged did not create $sock" >&2; exit 1; }
munge -S "$sock" -n </dev/null | unmunge -S "$sock" >/dev/null \
  || { echo "$me: munge round trip failed" >&2; exit 1; }

# ---- slurm.conf (what worked here: ../shared/peers/slurm/NOTES.md) ---------------------------
cat >"$dir/slurm.conf" <<EOF
# Single-node test cluster written by scripts/slurm/slurm-up.sh; everything lives in $dir
ClusterName=gran-$(basename "$dir" | tr -cd 'a-z0-9' | cut -c1-20)
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/slurmd-%n
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
SlurmdParameters=config_overrides
ReturnToService=2
MinJobAge=600
KillWait=5
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$dir/slurm.conf
printf 'export SLURM_CONF=%q\n' "$SLURM_CONF" >"$dir/env.sh"

# ---- slurmctld, slurmd ------------------------------------------------------------------------
wait_pidfile() {  # file name
  for _ in $(seq 100); do [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null && return 0; sleep 0.1; done
  echo "$me: $2 did not start (no live pid in $1)" >&2; return 1
}
slurmctld -f "$SLURM_CONF" </dev/null
wait_pidfile "$dir/run/slurmctld.pid" slurmctld
slurmd -f "$SLURM_CONF" -N "$node" </dev/null
wait_pidfile "$dir/run/slurmd.pid" slurmd

# ---- wait until the node is idle --------------------------------------------------------------
state=
for _ in $(seq 300); do
  state=$(sinfo -h -N -n "$node" -o %T 2>/dev/null | head -n1 || true)
  [ "$state" = idle ] && break
  sleep 0.1
done
[ "$state" = idle ] || { echo "$me: node $node is '${state:-unreachable}', not idle after 30 s" >&2; exit 1; }
echo "$me: Slurm up in $dir (node $node, $cpus CPUs, ports $ctld_port/$slurmd_port)" >&2
echo "export SLURM_CONF=$SLURM_CONF"
