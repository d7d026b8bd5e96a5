#!/bin/bash
# Preparation before/after (issue 15): dense specimens of two gen-assembly builds, seeds 1..SEEDS,
# compared as distributions: prepared e0, coordination Z (rattlers included), fabric anisotropy
# a = 2 (F1 - F2) of the Satake fabric (F1 >= F2 its eigenvalues), steps and CPU seconds per
# specimen; then the loading response of each specimen with ONE biaxial-load (the NEW build's):
# peak q/p, and q/p and e averaged over eps11 = 20-30 % (dem_series_stats) of
#   biaxial-load -I 1e-3 --no-reverse --snapshots-forward 0,30 --movement-increment 0.
# Prints a Markdown table: mean and sd per build, the difference new - old with its standard
# error (Welch) and t = difference / SE. One process at a time (CPU seconds are user time).
#   usage: tests/bench/dem_preparation.sh OLD_BIN NEW_BIN [SEEDS=10] [PRESET=dense] [N=676]
#   e.g.   tests/bench/dem_preparation.sh old-build/bin build/bin 10
#   FIRST_SEED=11 starts at seed 11 (seeds FIRST_SEED .. FIRST_SEED + SEEDS - 1)
set -euo pipefail
OLD=${1:?usage: dem_preparation.sh OLD_BIN NEW_BIN [SEEDS] [PRESET] [N]}
NEW=${2:?usage: dem_preparation.sh OLD_BIN NEW_BIN [SEEDS] [PRESET] [N]}
SEEDS=${3:-10}
PRESET=${4:-dense}
N=${5:-676}
S0=${FIRST_SEED:-1}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
param() { h5dump -d /parameters/gen-assembly "$1" | grep -o "\"$2\":[-0-9.e+]*" | head -1 | cut -d: -f2; }
anisotropy() {
  h5dump -y -w 0 -m %.12g -o "$W/fab" -d /observables/fabric/value "$1" > /dev/null
  tr ',' ' ' < "$W/fab" | xargs | awk '{print 2 * sqrt(($1 - $4) ^ 2 + 4 * $2 ^ 2)}'
}
: > "$W/rows"
for build in old new; do
  BIN=$OLD; [ $build = new ] && BIN=$NEW
  for s in $(seq "$S0" $((S0 + SEEDS - 1))); do
    A=$W/$build$s.h5
    /usr/bin/time -f "%U" -o "$W/t" "$BIN/gen-assembly" -q --preset "$PRESET" -n "$N" --seed "$s" -o "$A"
    e0=$(param "$A" void_ratio)
    z=$(param "$A" coordination)
    st=$(( $(param "$A" steps_compaction) + $(param "$A" steps_relaxation) ))
    a=$(anisotropy "$A")
    cpu=$(cat "$W/t")
    "$NEW/biaxial-load" -q "$A" -o "$W/o.h5" -I 1e-3 --no-reverse --snapshots-forward 0,30 --movement-increment 0
    read -r qp e _ _ _ peak < <("$NEW/dem_series_stats" "$W/o.h5" 1 0.2 0.3)
    echo "$build $s $e0 $z $a $st $cpu $peak $qp $e" >> "$W/rows"
    echo "$build seed $s: e0=$e0 Z=$z a=$a steps=$st cpu=${cpu}s peak q/p=$peak q/p(20-30%)=$qp e(20-30%)=$e" >&2
  done
done
awk '
  BEGIN { split("e0 Z fabric_anisotropy steps CPU_s peak_q/p q/p_20-30% e_20-30%", name, " ") }
  { b = $1; n[b]++; for (c = 3; c <= 10; c++) { v = $c; s[b, c] += v; s2[b, c] += v * v } }
  END {
    print "| quantity | old mean | old sd | new mean | new sd | new - old | SE | t |"
    print "|---|---|---|---|---|---|---|---|"
    for (c = 3; c <= 10; c++) {
      for (k = 1; k <= 2; k++) {
        b = (k == 1 ? "old" : "new"); m[b] = s[b, c] / n[b]
        sd[b] = n[b] > 1 ? sqrt((s2[b, c] - n[b] * m[b] ^ 2) / (n[b] - 1)) : 0
      }
      d = m["new"] - m["old"]; se = sqrt(sd["old"] ^ 2 / n["old"] + sd["new"] ^ 2 / n["new"])
      f = (c == 6) ? "%.0f" : (c == 7 ? "%.2f" : "%.4f")
      printf "| %s | " f " | " f " | " f " | " f " | %+.4g | %.2g | %s |\n", name[c - 2], m["old"], sd["old"], m["new"], sd["new"], d, se, (se > 0 ? sprintf("%+.2f", d / se) : "-")
    }
  }' "$W/rows"
echo
echo "$PRESET specimens of $N disks, seeds $S0..$((S0 + SEEDS - 1)); CPU s = user time of gen-assembly per specimen."
echo "command: FIRST_SEED=$S0 tests/bench/dem_preparation.sh $OLD $NEW $SEEDS $PRESET $N"
