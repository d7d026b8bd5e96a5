#!/usr/bin/env bash
# Study benchmark (issue 5): wall time and core-seconds of `make study` at the default scale,
# the share of each stage, and a projection for the full study (50 + 50 specimens) on this machine.
#   usage: tests/bench/study_bench.sh [BUILD_DIR] [make arguments...]
# Per-specimen stages scale with the number of specimens. The projection multiplies every stage,
# the pooled entropy stage included, by the specimen ratio: a LOWER BOUND for the entropy stage,
# which grows faster than linearly (measured 4.4x for 4x the specimens, the KDE of the heavy-tailed
# joints 6-7x on its exact O(N^2) path; README, "Study mode").
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd); src=$(cd "$here/../.." && pwd)
B=${1:-build}; shift || true
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
export STUDY_TIMES=$out/times.txt; : > "$STUDY_TIMES"
t0=$(date +%s.%N)
make -C "$src" --no-print-directory study OUT="$out/study" BUILD="$B" RUN="bash $here/study_timed_run.sh" \
  -o build -o deps "$@" > "$out/make.log" 2>&1 || { tail -30 "$out/make.log"; exit 1; }
wall=$(echo "$(date +%s.%N) - $t0" | bc)
spec=$(make -C "$src" --no-print-directory -s -f Makefile help "$@" | sed -n 's/.*SPECIMENS=\([0-9]*\).*/\1/p' | head -1)
awk -v wall="$wall" -v spec="$spec" -v nproc="$(nproc)" '
  { w[$1] += $2; c[$1] += $3; n[$1]++; tot += $3 }
  END {
    printf "make study at the default scale: %d specimens per density, wall %.1f s on %d cores, %.1f core-s in the tools\n\n", spec, wall, nproc, tot
    printf "| stage | runs | core-s | share | core-s per run |\n|---|---|---|---|---|\n"
    for (s in c) printf "| %s | %d | %.1f | %.0f %% | %.1f |\n", s, n[s], c[s], 100 * c[s] / tot, c[s] / n[s]
    full = 50 / spec; proj = 0
    for (s in c) proj += c[s] * full
    printf "\nlinear projection for SPECIMENS=50 (every stage x %.0f; a lower bound, the entropy stage grows faster): %.0f core-s = %.1f core-h; %.1f h wall on %d cores\n", full, proj, proj / 3600, proj / 3600 / nproc, nproc
  }' "$STUDY_TIMES"
# keep the per-recipe times for a caller (tests/bench/study_growth.sh)
if [ -n "${STUDY_BENCH_TIMES:-}" ]; then cp "$STUDY_TIMES" "$STUDY_BENCH_TIMES"; echo "$wall" > "$STUDY_BENCH_TIMES.wall"; fi
