#!/bin/bash
# Compaction benchmark (issue 2): void ratio of the dense and loose presets over seeds, with the
# steps and CPU time per specimen. Prints a Markdown table.
#   usage: tests/bench/dem_compaction.sh [BUILD_DIR] [SEEDS] [N]
#   e.g.   tests/bench/dem_compaction.sh build-dem 10 676
# MU_TABLE=1 also prints e against mu_c and the gas damping (seed 1, dem_compaction_probe).
set -euo pipefail
B=${1:-build}
SEEDS=${2:-10}
N=${3:-676}
GEN=$B/bin/gen-assembly
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
param() { h5dump -d /parameters/gen-assembly "$1" | grep -o "\"$2\":[-0-9.e+]*" | head -1 | cut -d: -f2; }
echo "| preset | mu_c | seeds | mean e | std e | min e | max e | mean steps | mean CPU s |"
echo "|---|---|---|---|---|---|---|---|---|"
for preset in dense loose; do
  rows=""
  for s in $(seq 1 "$SEEDS"); do
    t0=$(date +%s.%N)
    /usr/bin/time -f "%U" -o "$W/t" "$GEN" -q --preset $preset -n "$N" --seed "$s" -o "$W/$preset$s.h5"
    e=$(param "$W/$preset$s.h5" void_ratio)
    sc=$(param "$W/$preset$s.h5" steps_compaction)
    sr=$(param "$W/$preset$s.h5" steps_relaxation)
    mu=$(param "$W/$preset$s.h5" mu_compaction)
    rows+="$e $((sc + sr)) $(cat "$W/t") $mu"$'\n'
    echo "$preset seed $s: e=$e steps=$((sc + sr)) cpu=$(cat "$W/t")s" >&2
  done
  printf "%s" "$rows" | awk -v p=$preset -v n="$SEEDS" '{e[NR]=$1; s+=$1; st+=$2; c+=$3; mu=$4}
    END {m=s/NR; for(i=1;i<=NR;i++){v+=(e[i]-m)^2; if(i==1||e[i]<lo)lo=e[i]; if(i==1||e[i]>hi)hi=e[i]}
         printf "| %s | %s | %d | %.4f | %.4f | %.4f | %.4f | %.0f | %.1f |\n", p, mu, NR, m, sqrt(v/(NR-1)), lo, hi, st/NR, c/NR}'
done
echo
echo "command: tests/bench/dem_compaction.sh $B $SEEDS $N  (N=$N disks, kappa 1e4, gen-assembly defaults)"
if [ "${MU_TABLE:-0}" = 1 ]; then
  echo
  echo "e against compaction friction and gas damping (seed 1, shrink rate 1e-3):"
  for mu in 0 0.1 0.2 0.5; do for d in 0.01 0.1 1; do
    "$B/bin/dem_compaction_probe" mu $mu damp $d sdamp 1 seed 1 | cut -d' ' -f1-3,7,8
  done; done
fi
