#!/bin/bash
# Throughput against LAMMPS (issue 3): the SAME specimen (exported to a LAMMPS data file), the
# same contact law (kn = kt = 1e4, mu = 0.5, no dashpots), dt = 1e-3 and number of steps of
# forward biaxial loading at constant mean stress, on 676, 2704 and 10816 disks (the 676-disk
# specimen tiled 1x1, 2x2, 4x4). One core each (LAMMPS serial, our engine single-threaded).
# Rates are also given per CPU-second (LAMMPS: its "% CPU use" line).
# DEM_TARGET=AVX2 (or AVX3, SSE4, SSSE3, SCALAR) restricts our pair pass and integrator to that
# Highway target (dem_throughput --dem-target), to time each SIMD path of the same binary.
#   usage: [DEM_TARGET=NAME] tests/bench/dem_throughput.sh [BUILD_DIR] [ASSEMBLY.h5] [STEPS_676]
set -euo pipefail
B=${1:-build}
A=${2:-}
S=${3:-100000}
IN=$(cd "$(dirname "$0")/../../.." && pwd)/shared/peers/lammps/in.bench
[ -f "$IN" ] || IN=/work/shared/peers/lammps/in.bench
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
if [ -z "$A" ]; then
  A=$W/a.h5
  "$B/bin/gen-assembly" -q --preset loose --seed 1 -o "$A"
fi
export OMP_NUM_THREADS=1
TARGET=()
[ -n "${DEM_TARGET:-}" ] && TARGET=(--dem-target "$DEM_TARGET")
# The machine is a shared VM whose speed drifts between runs: each size is run REPS times (default
# 3), ours and LAMMPS back to back in each round, and the table gives medians over the rounds
# (the ratio column is the median of the per-round ratios).
REPS=${REPS:-3}
med() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : 0.5 * (a[NR / 2] + a[NR / 2 + 1])}'; }
echo "| disks | steps | rounds | ours steps/s (wall) | LAMMPS steps/s (wall) | ratio (wall) | ours steps/CPU-s | LAMMPS steps/CPU-s | ratio (CPU) | ours ns/particle-step (CPU) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for tile in 1 2 4; do
  steps=$((S / (tile * tile)))
  : > "$W/rounds"
  for r in $(seq "$REPS"); do
    read -r n _ _ ours_w _ ours_c _ _ < <("$B/bin/dem_throughput" ${TARGET[@]+"${TARGET[@]}"} "$A" $tile $steps 1e-3 "$W/t$tile.data")
    lmp -in "$IN" -var data "$W/t$tile.data" -var kn 1e4 -var dt 1e-3 -var nsteps $steps -log "$W/log$tile" -screen none > /dev/null 2>&1
    lw=$(grep -o "tau/day, [0-9.]* timesteps/s" "$W/log$tile" | awk '{print $2}')
    cpu=$(grep -o "[0-9.]*% CPU use" "$W/log$tile" | cut -d% -f1)
    lc=$(awk -v w="$lw" -v c="$cpu" 'BEGIN{printf "%.1f", w / (c / 100)}')
    echo "$n $ours_w $lw $ours_c $lc" >> "$W/rounds"
  done
  n=$(awk 'NR==1{print $1}' "$W/rounds")
  ow=$(awk '{print $2}' "$W/rounds" | med); lw=$(awk '{print $3}' "$W/rounds" | med)
  oc=$(awk '{print $4}' "$W/rounds" | med); lc=$(awk '{print $5}' "$W/rounds" | med)
  rw=$(awk '{print $2 / $3}' "$W/rounds" | med); rc=$(awk '{print $4 / $5}' "$W/rounds" | med)
  awk -v n=$n -v s=$steps -v R=$REPS -v ow=$ow -v lw=$lw -v rw=$rw -v oc=$oc -v lc=$lc -v rc=$rc 'BEGIN{
    printf "| %d | %d | %d | %.0f | %.0f | %.2f | %.0f | %.0f | %.2f | %.1f |\n", n, s, R, ow, lw, rw, oc, lc, rc, 1e9/(oc*n)}'
done
echo
echo "command: ${DEM_TARGET:+DEM_TARGET=$DEM_TARGET }REPS=$REPS tests/bench/dem_throughput.sh $B ${2:-<loose seed 1>} $S ; LAMMPS: lmp -in in.bench -var data FILE -var kn 1e4 -var dt 1e-3 -var nsteps STEPS"
echo "kernel: $("$B/bin/dem_throughput" ${TARGET[@]+"${TARGET[@]}"} --kernel 2>/dev/null || echo unknown)"
