#!/bin/bash
# Preparation before/after (issue 15): dense specimens of two gen-assembly builds, seeds 1..SEEDS,
# compared as distributions: prepared e0, coordination Z (rattlers included), fabric anisotropy
# a = 2 (F1 - F2) of the Satake fabric (F1 >= F2 its eigenvalues), steps and CPU seconds per
# specimen; then the loading response of each specimen with ONE biaxial-load (the NEW build's):
# peak q/p, and q/p and e averaged over eps11 = 20-30 % (dem_series_stats) of
#   biaxial-load -I 1e-3 --no-reverse --snapshots-forward 0,30 --movement-increment 0.
# Prints a Markdown table: mean and sd per build, the difference new - old with its standard
# error (Welch), t = difference / SE and the two-sample Kolmogorov-Smirnov D with its p. One process
# at a time (CPU seconds are user time).
#   usage: tests/bench/dem_preparation.sh OLD_BIN NEW_BIN [SEEDS=10] [PRESET=dense] [N=676]
#   e.g.   tests/bench/dem_preparation.sh old-build/bin build/bin 10
#   FIRST_SEED=11 starts at seed 11 (seeds FIRST_SEED .. FIRST_SEED + SEEDS - 1); ROWS=FILE appends
#   the per-specimen rows to FILE; dem_preparation.sh --summary FILE... prints the table of saved
#   rows (e.g. two runs of 10 seeds pooled: the same as one run of 20, CPU s aside)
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
# Table of a rows file (build seed e0 Z a steps cpu peak qp e per line): mean and sd per build,
# difference new - old, its Welch SE, t, and the two-sample Kolmogorov-Smirnov D with its
# asymptotic p (Stephens' correction; Numerical Recipes 14.3): the distributions, not only the means.
summary() {
  python3 - "$@" <<'PY'
import math, sys
rows = [l.split() for f in sys.argv[1:] for l in open(f) if l.strip()]
names = ["e0", "Z", "fabric anisotropy", "steps", "CPU s", "peak q/p", "q/p 20-30 %", "e 20-30 %"]
fmt = ["%.4f", "%.4f", "%.4f", "%.0f", "%.2f", "%.4f", "%.4f", "%.4f"]
def ms(v):
    m = sum(v) / len(v)
    return m, (math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0)
def ks(a, b):
    d = max(abs(sum(v <= x for v in a) / len(a) - sum(v <= x for v in b) / len(b)) for x in a + b)
    ne = len(a) * len(b) / (len(a) + len(b))
    lam = (math.sqrt(ne) + 0.12 + 0.11 / math.sqrt(ne)) * d
    p = 1.0 if lam < 1e-3 else 2 * sum((-1) ** (k - 1) * math.exp(-2 * k * k * lam * lam) for k in range(1, 101))
    return d, min(1.0, max(0.0, p))
print("| quantity | old mean | old sd | new mean | new sd | new - old | SE | t | KS D (p) |")
print("|---|---|---|---|---|---|---|---|---|")
for c, (name, f) in enumerate(zip(names, fmt)):
    o = [float(r[2 + c]) for r in rows if r[0] == "old"]
    n = [float(r[2 + c]) for r in rows if r[0] == "new"]
    (mo, so), (mn, sn) = ms(o), ms(n)
    se = math.sqrt(so ** 2 / len(o) + sn ** 2 / len(n))
    d, p = ks(o, n)
    t = "%+.2f" % ((mn - mo) / se) if se > 0 else "-"
    print(("| %s | " + f + " | " + f + " | " + f + " | " + f + " | %+.3g | %.2g | %s | %.2f (%.2f) |")
          % (name, mo, so, mn, sn, mn - mo, se, t, d, p))
print()
print("old: %d specimens, new: %d" % (len(o), len(n)))
PY
}
if [ "${1:-}" = --summary ]; then shift; summary "$@"; exit 0; fi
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
[ -z "${ROWS:-}" ] || cat "$W/rows" >> "$ROWS"
summary "$W/rows"
echo
echo "$PRESET specimens of $N disks, seeds $S0..$((S0 + SEEDS - 1)); CPU s = user time of gen-assembly per specimen."
echo "command: FIRST_SEED=$S0 tests/bench/dem_preparation.sh $OLD $NEW $SEEDS $PRESET $N"
