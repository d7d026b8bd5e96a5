#!/bin/bash
# Compaction benchmark (issue 2): void ratio of the dense and loose presets over seeds, with the
# steps and CPU time per specimen. Prints a Markdown table.
#   usage: tests/bench/dem_compaction.sh [BUILD_DIR] [SEEDS] [N]
#   e.g.   tests/bench/dem_compaction.sh build-dem 10 676
# MU_TABLE=1 also prints e after seizing against mu_c and the protocol (seed 1, dem_compaction_probe):
# the rows of the README's protocol table.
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
         sd = NR > 1 ? sprintf("%.4f", sqrt(v/(NR-1))) : "-"
         printf "| %s | %s | %d | %.4f | %s | %.4f | %.4f | %.0f | %.1f |\n", p, mu, NR, m, sd, lo, hi, st/NR, c/NR}'
done
echo
echo "command: tests/bench/dem_compaction.sh $B $SEEDS $N  (N=$N disks, kappa 1e4, gen-assembly defaults)"
if [ "${MU_TABLE:-0}" = 1 ]; then
  # e after seizing against the compaction friction mu_c and the protocol (seed 1, N disks): every
  # row of the README's protocol table. Damping "gas / seize" in 1/time, shrink rate 1e-3 and gas
  # rms speed 1 unless the row sets them (rate, speed); the dense preset's protocol is rate 1e-2,
  # speed 2, damping 0.003 / 0.02 (until issue 15 damped to the end at 0.1 t_crit; the preset
  # now runs these damped stages at 0.2 t_crit and hands over to FIRE once jammed: its own row);
  # the loose preset's is damping 0.04 at mu_c 0.5.
  echo
  echo "| mu_c | protocol | e after seizing | steps to seize | probe arguments |"
  echo "|---|---|---|---|---|"
  dense_protocol="speed 2 rate 1e-2 damp 0.003 sdamp 0.02"
  while IFS='|' read -r mu label args; do
    out=$("$B/bin/dem_compaction_probe" mu "$mu" $args seed 1 n "$N")
    e=$(printf "%s" "$out" | sed -n 's/.*e_seized=\([0-9.]*\).*/\1/p')
    st=$(printf "%s" "$out" | sed -n 's/.*steps=\([0-9]*\)+.*/\1/p')
    echo "| $mu | $label | $e | $st | mu $mu $args |"
  done <<ROWS
0.2|damping 0.01 / 0.01|damp 0.01 sdamp 0.01
0.2|damping 0.1 / 0.1|damp 0.1 sdamp 0.1
0.2|damping 1 / 1|damp 1 sdamp 1
0.2|dense preset's protocol|$dense_protocol
0.1|damping 0.01 / 0.01|damp 0.01 sdamp 0.01
0.1|dense preset's protocol|$dense_protocol
0.0|damping 0.01 / 0.01|damp 0.01 sdamp 0.01
0.0|damping 0.01 / 0.02|damp 0.01 sdamp 0.02
0.0|damping 1 / 1|damp 1 sdamp 1
0.0|dense preset's protocol, damped to the end at 0.1 t_crit (the dense preset until issue 15)|$dense_protocol
0.0|the dense preset: damped stages at 0.2 t_crit, FIRE once jammed|$dense_protocol cdtf 0.2 fire 1 fireub 1e-4
0.5|damping 0.01 / 0.01|damp 0.01 sdamp 0.01
0.5|damping 0.04 (the loose preset)|damp 0.04
0.5|damping 0.3 / 0.3|damp 0.3 sdamp 0.3
0.5|damping 1 / 1|damp 1 sdamp 1
ROWS
fi
