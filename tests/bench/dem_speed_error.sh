#!/bin/bash
# Speed against error (issue 3, reduced): forward loading of ONE specimen to 30 % at several
# inertial numbers I and stiffnesses kappa; for each, CPU seconds and the critical-state q/p and
# e (means over eps11 = 20-30 %) against the slowest, stiffest setting. One specimen only, so the
# differences include specimen noise (~0.02-0.05 in q/p for 676 disks): read trends, not digits.
#   usage: tests/bench/dem_speed_error.sh [BUILD_DIR] [ASSEMBLY.h5] ["I list"] ["kappa list"]
set -euo pipefail
B=${1:-build}
A=${2:-}
IS=${3:-"1e-2 3e-3 1e-3 3e-4"}
KS=${4:-"1e3 1e4"}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
if [ -z "$A" ]; then A=$W/a.h5; "$B/bin/gen-assembly" -q --preset dense --seed 1 -o "$A"; fi
rows=()
for k in $KS; do for i in $IS; do
  /usr/bin/time -f "%U %M" -o "$W/t" "$B/bin/biaxial-load" -q "$A" -o "$W/o.h5" -I $i --kappa $k --no-reverse \
    --snapshots-forward 0,30 --movement-increment 0 --series-every 200
  read -r cpu mem < "$W/t"
  read -r qp e n sm sx < <("$B/bin/dem_series_stats" "$W/o.h5" 1 0.2 0.3)
  rows+=("$i $k $cpu $mem $qp $e $sm $sx")
  echo "I=$i kappa=$k cpu=${cpu}s q/p=$qp e=$e" >&2
done; done
ref=${rows[-1]}
for r in "${rows[@]}"; do
  if [ "$(echo "$r" | cut -d' ' -f1)" = "$(echo "$IS" | awk '{print $NF}')" ] && [ "$(echo "$r" | cut -d' ' -f2)" = "$(echo "$KS" | awk '{print $NF}')" ]; then ref=$r; fi
done
echo "| I | kappa | CPU s | peak RSS MB | q/p (20-30%) | e (20-30%) | d(q/p) vs ref | d(e) vs ref | servo mean abs | servo max abs |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for r in "${rows[@]}"; do
  echo "$r $ref" | awk '{printf "| %s | %s | %.1f | %.1f | %.4f | %.4f | %+.4f | %+.4f | %.4f | %.4f |\n", $1, $2, $3, $4/1024, $5, $6, $5-$13, $6-$14, $7, $8}'
done
echo
echo "reference: the last I and kappa of the lists; command: tests/bench/dem_speed_error.sh $B ${2:-<dense seed 1>} \"$IS\" \"$KS\""
