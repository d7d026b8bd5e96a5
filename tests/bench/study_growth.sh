#!/usr/bin/env bash
# Measured growth of the study's cost with the number of specimens (issue 15): runs
# tests/bench/study_bench.sh at SPECIMENS=A and at SPECIMENS=B (default 2 and 8) with the same
# make arguments, and prints per stage the core-s at each, their ratio, the growth exponent
# g = log(ratio) / log(B / A), and a projection to 50 specimens per density from the exponent
# (a projection, labelled as such: the pooled entropy stage grows faster than linearly).
#   usage: tests/bench/study_growth.sh [BUILD_DIR] [A] [B] [make arguments...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
B=${1:-build}; A=${2:-2}; C=${3:-8}; shift 3 2>/dev/null || shift $#
t=$(mktemp -d); trap 'rm -rf "$t"' EXIT
for s in "$A" "$C"; do
  echo "study_growth: SPECIMENS=$s ..." >&2
  STUDY_BENCH_TIMES=$t/times.$s bash "$here/study_bench.sh" "$B" SPECIMENS="$s" "$@" > "$t/bench.$s.txt"
done
echo "make study at SPECIMENS=$A and $C per density ($*): wall $(printf %.0f "$(cat "$t/times.$A.wall")") s and $(printf %.0f "$(cat "$t/times.$C.wall")") s on $(nproc) cores"
echo
awk -v a="$A" -v b="$C" '
  FNR == 1 { f++ }
  { c[f, $1] += $3; st[$1] = 1 }
  END {
    printf "| stage | core-s at %d | core-s at %d | ratio | growth exponent | projected core-s at 50 |\n|---|---|---|---|---|---|\n", a, b
    for (s in st) {
      r = c[2, s] / c[1, s]; g = log(r) / log(b / a); p = c[2, s] * (50 / b) ^ g
      ta += c[1, s]; tb += c[2, s]; tp += p
      printf "| %s | %.1f | %.1f | %.2f | %.2f | %.0f |\n", s, c[1, s], c[2, s], r, g, p
    }
    printf "| all | %.1f | %.1f | %.2f | %.2f | %.0f (%.1f h on 2 cores) |\n", ta, tb, tb / ta, log(tb / ta) / log(b / a), tp, tp / 7200
  }' "$t/times.$A" "$t/times.$C"
echo
echo "command: bash tests/bench/study_growth.sh $B $A $C $*"
