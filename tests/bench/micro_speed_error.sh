#!/bin/bash
# Speed against error of the MICRO-STRUCTURE (issue 15): the rate (and time step, damping) chosen
# by what the study measures, not only by the bulk curves. K dense + K loose specimens are loaded
# forward to 30 % at each setting; snapshots every 1 % over eps11 = 20-30 % go through topo-voids
# and extract-micro. tests/bench/micro_speed_error.py then compares every setting with the LAST
# (the slowest, the reference) ON THE SAME SPECIMENS: rattler fraction, 2M'/N', voids, contacts
# and non-rattlers per snapshot, q/p and e (paired differences with 95 % CIs), the dense-loose
# e_cs gap, and the KL divergence of the pooled critical-state distributions of a few quantities
# against the reference's own specimen-to-specimen KL (the noise floor). Prints Markdown tables,
# writes a JSON and an SVG figure.
#   usage: tests/bench/micro_speed_error.sh BUILD_DIR WORK_DIR [K=4] [JOBS=2]
#   SETTINGS="I=1e-3|I=1e-4,dt=0.14|...|I=3e-5"  (keys I, dt, damping, kappa, slow=I_SLOW:PERCENT for
#   the rate schedule of biaxial-load --slow-inertial-number/--slow-strain; the last is the reference)
# WORK_DIR is kept: finished runs are skipped and an interrupted run resumes (biaxial-load --resume),
# so the sweep can be extended (more specimens, more settings) without recomputing.
set -euo pipefail
B=$(cd "${1:?usage: micro_speed_error.sh BUILD_DIR WORK_DIR [K] [JOBS]}" && pwd)
W=${2:?usage: micro_speed_error.sh BUILD_DIR WORK_DIR [K] [JOBS]}
K=${3:-4}
JOBS=${4:-2}
SETTINGS=${SETTINGS:-"I=1e-3|I=3e-4|I=3e-4,dt=0.14|I=3e-4,damping=1|I=1e-4|I=1e-4,dt=0.14|I=3e-5"}
mkdir -p "$W"
W=$(cd "$W" && pwd)
HERE=$(cd "$(dirname "$0")" && pwd)
SNAPS=0,20,21,22,23,24,25,26,27,28,29,30
# MOVEMENTS=1: record the movements over d_eps = 1e-4 after each snapshot (the study's default) and
# compare the movement quantities too (use a WORK of its own: the tags do not say it)
if [ "${MOVEMENTS:-0}" = 1 ]; then MOVE_OPTS="--movement-increment 1e-4" MICRO_OPTS=""
else MOVE_OPTS="--movement-increment 0" MICRO_OPTS="--movements skip"; fi

flags() {  # "I=1e-4,dt=0.14" -> biaxial-load options
  local out="" kv v
  IFS=',' read -ra kv <<< "$1"
  for x in "${kv[@]}"; do
    case ${x%%=*} in
      I) out+=" --inertial-number ${x#*=}" ;; dt) out+=" --dt-fraction ${x#*=}" ;;
      damping) out+=" --damping ${x#*=}" ;; kappa) out+=" --kappa ${x#*=}" ;;
      slow) v=${x#*=}; out+=" --slow-inertial-number ${v%%:*} --slow-strain ${v#*:}" ;;
      *) echo "micro_speed_error.sh: unknown setting key '${x%%=*}' in '$1'" >&2; exit 2 ;;
    esac
  done
  echo "$out"
}

# one job: specimen directory + setting label; skipped when its micro file exists
job() {
  local d=$1 set=$2 tag=${2//[=,]/_}
  [ -s "$d/$tag.micro.h5" ] && return 0
  if [ ! -s "$d/$tag.traj.h5" ] || [ -e "$d/$tag.traj.h5.ckpt" ]; then
    # CPU time accumulates over resumed pieces (a killed run resumes from its checkpoint)
    # shellcheck disable=SC2046
    /usr/bin/time -f "%U %S %M" -a -o "$d/$tag.time" "$B/bin/biaxial-load" -q "$d/assembly.h5" -o "$d/$tag.traj.h5" \
      --resume --no-reverse --snapshots-forward $SNAPS $MOVE_OPTS --series-every 200 $(flags "$set") || return 1
  fi
  "$B/bin/topo-voids" -q "$d/$tag.traj.h5" -o "$d/$tag.voids.h5" || return 1
  "$B/bin/extract-micro" -q $MICRO_OPTS "$d/$tag.traj.h5" "$d/$tag.voids.h5" -o "$d/$tag.micro.h5" || return 1
  rm -f "$d/$tag.voids.h5"
  echo "done $(basename "$d") $set: $(awk '{s += $1 + $2} END {print s}' "$d/$tag.time") CPU-s" >&2
}
export -f job flags
export B SNAPS
export MOVE_OPTS MICRO_OPTS

for preset in dense loose; do for s in $(seq "$K"); do
  d=$W/$preset$s; mkdir -p "$d"
  [ -s "$d/assembly.h5" ] || "$B/bin/gen-assembly" -q --preset "$preset" --seed "$s" -o "$d/assembly.h5"
done; done
# the slowest settings first (the list is ordered cheap -> reference), so the jobs finish together
IFS='|' read -ra SET <<< "$SETTINGS"
for ((i = ${#SET[@]} - 1; i >= 0; i--)); do
  for preset in dense loose; do for s in $(seq "$K"); do echo "$W/$preset$s ${SET[i]}"; done; done
done | xargs -P "$JOBS" -L 1 bash -c 'job "$0" "$1"'
/usr/bin/python3 "$HERE/micro_speed_error.py" "$W" "$K" "$SETTINGS" --json "$W/micro_speed_error.json" --svg "$W/micro_speed_error.svg"
echo "command: SETTINGS=\"$SETTINGS\" tests/bench/micro_speed_error.sh BUILD $W $K $JOBS"
