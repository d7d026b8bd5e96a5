#!/usr/bin/env bash
# Study benchmark (issues 5, 15): wall time and core-seconds of `make study` (default scale, or
# any make arguments, e.g. SCALE=full for the full study), the share of each stage, and below 50
# specimens a projection for the full study (50 + 50 specimens) on this machine.
#   usage: tests/bench/study_bench.sh [BUILD_DIR] [make arguments...]
#   STUDY_BENCH_OUT=DIR keeps the study and its per-recipe times in DIR instead of a temporary
#   folder: a run of hours that is interrupted resumes there (make redoes only what is missing;
#   the times of the recipes already done are kept, the wall is summed over the sessions).
# Per-specimen stages scale with the number of specimens. The projection multiplies every stage,
# the pooled entropy stage included, by the specimen ratio: a LOWER BOUND for the entropy stage,
# which grows faster than linearly (measured 4.4x for 4x the specimens, the KDE of the heavy-tailed
# joints 6-7x on its exact O(N^2) path; README, "Study mode").
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd); src=$(cd "$here/../.." && pwd)
B=${1:-build}; shift || true
if [ -n "${STUDY_BENCH_OUT:-}" ]; then
  out=$STUDY_BENCH_OUT; mkdir -p "$out"; touch "$out/times.txt" "$out/wall.txt"
else
  out=$(mktemp -d); trap 'rm -rf "$out"' EXIT; : > "$out/times.txt"; : > "$out/wall.txt"
fi
export STUDY_TIMES=$out/times.txt
t0=$(date +%s.%N)
make -C "$src" --no-print-directory study OUT="$out/study" BUILD="$B" RUN="bash $here/study_timed_run.sh" \
  -o build -o deps "$@" >> "$out/make.log" 2>&1 || { echo "$(date +%s.%N) - $t0" | bc >> "$out/wall.txt"; tail -30 "$out/make.log"; exit 1; }
echo "$(date +%s.%N) - $t0" | bc >> "$out/wall.txt"
wall=$(awk '{ w += $1 } END { print w }' "$out/wall.txt")
spec=$(make -C "$src" --no-print-directory -s -f Makefile help "$@" | sed -n 's/.*SPECIMENS=\([0-9]*\).*/\1/p' | head -1)
awk -v wall="$wall" -v spec="$spec" -v nproc="$(nproc)" -v args="${*:-(default scale)}" '
  { w[$1] += $2; c[$1] += $3; n[$1]++; tot += $3
    # span: first start (end - wall) to last end; lines without an end time (older runs) give none
    if (NF >= 5) { b = $5 - $2; if (!($1 in t0) || b < t0[$1]) t0[$1] = b; if ($5 > t1[$1]) t1[$1] = $5 } }
  END {
    printf "make study %s: %d specimens per density, wall %.1f s on %d cores, %.1f core-s in the tools\n\n", args, spec, wall, nproc, tot
    printf "| stage | runs | core-s | share | core-s per run | span (s) |\n|---|---|---|---|---|---|\n"
    split("gen-assembly biaxial-load topo-voids extract-micro entropy-estimate stationarity-test study-report draw-assembly", order, " ")
    for (i = 1; i in order; i++) { s = order[i]; if (s in c) { seen[s] = 1; row(s) } }
    for (s in c) if (!(s in seen)) row(s)
    if (spec >= 50) exit
    full = 50 / spec; proj = 0
    for (s in c) proj += c[s] * full
    printf "\nlinear projection for SPECIMENS=50 (every stage x %.0f; a lower bound, the entropy stage grows faster): %.0f core-s = %.1f core-h; %.1f h wall on %d cores\n", full, proj, proj / 3600, proj / 3600 / nproc, nproc
  }
  function row(s) {
    printf "| %s | %d | %.1f | %.0f %% | %.1f | %s |\n", s, n[s], c[s], 100 * c[s] / tot, c[s] / n[s], (s in t0) ? sprintf("%.0f", t1[s] - t0[s]) : "n/a"
  }' "$STUDY_TIMES"
# keep the per-recipe times for a caller (tests/bench/study_growth.sh)
if [ -n "${STUDY_BENCH_TIMES:-}" ]; then cp "$STUDY_TIMES" "$STUDY_BENCH_TIMES"; echo "$wall" > "$STUDY_BENCH_TIMES.wall"; fi
