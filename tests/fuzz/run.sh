#!/usr/bin/env bash
# Builds the libFuzzer targets of the readers (clang, its own build directory) and runs each for
# a fixed number of executions (`make fuzz`; not part of `make test`). Prints one line per
# target: executions, seconds, coverage, findings. Crash inputs land in BUILD/fuzz-findings/
# (each one becomes a regression test of the normal suite, see tests/fuzz/README.md).
# usage: tests/fuzz/run.sh [RUNS_HDF5 [RUNS_TEXT]]   (defaults 20000 and 100000)
#   FUZZ_BUILD=dir (default build-fuzz), FUZZ_JOBS=n (build jobs, default 2),
#   FUZZ_TARGETS="fuzz_text ..." (default all), FUZZ_MAX_SECONDS (per target, default 900)
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${FUZZ_BUILD:-$src/build-fuzz}
runs_h5=${1:-20000}
runs_text=${2:-100000}
targets=${FUZZ_TARGETS:-fuzz_h5md fuzz_voids fuzz_micro fuzz_text fuzz_checkpoint}
for c in clang-14 clang++-14; do
  command -v $c >/dev/null || { echo "fuzz: $c not found (scripts/deps.sh fuzz)" >&2; exit 1; }
done
CC=clang-14 CXX=clang++-14 cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRAN_FUZZ=ON >/dev/null
# shellcheck disable=SC2086
cmake --build "$build" -j "${FUZZ_JOBS:-2}" --target $targets -- --no-print-directory |
  grep -v -e '^\[ *[0-9]*%\] Built target' || true
findings=$build/fuzz-findings
mkdir -p "$findings"
status=0
printf '%-16s %10s %8s %8s %s\n' target executions seconds coverage findings
for t in $targets; do
  case $t in fuzz_text|fuzz_checkpoint) runs=$runs_text ;; *) runs=$runs_h5 ;; esac
  corpus=$build/fuzz-corpus/$t
  mkdir -p "$corpus"
  if [ "$t" = fuzz_text ] && [ -z "$(ls -A "$corpus")" ]; then  # one valid file per reader (first byte picks it)
    printf '\000# x y\n1.0 2.0\n3 4\n' >"$corpus/seed-samples"
    printf '\001title\n\n2 atoms\n1 atom types\n0 4 xlo xhi\n0 4 ylo yhi\n\nAtoms # sphere\n\n1 1 1 1.5 0.5 0.5 0\n2 1 1 1.5 1.5 0.5 0\n\nVelocities\n\n1 0 0 0 0 0 0\n2 0 0 0 0 0 0\n' >"$corpus/seed-lammps"
    printf '\002{"provenance": [{"tool": "a", "version": "1"}], "results": []}' >"$corpus/seed-json"
  fi
  log=$build/fuzz-$t.log
  start=$(date +%s)
  rc=0
  # the HDF5 targets make their own seed files; fuzz_checkpoint writes its seed into the corpus
  (cd "$build" && GRAN_FUZZ_SEEDS=$corpus "$build/bin/$t" -runs="$runs" -max_total_time="${FUZZ_MAX_SECONDS:-900}" \
      -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$findings/$t-" "$corpus") \
      >"$log" 2>&1 || rc=$?
  secs=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  found=$(find "$findings" -name "$t-*" | wc -l)
  note=$found
  if [ "$rc" -ne 0 ]; then
    note="$found (exit $rc: $(grep -m1 -E 'ERROR|SUMMARY|deadly|timeout|out-of-memory' "$log" || echo see "$log"))"
    status=1
  fi
  printf '%-16s %10s %8s %8s %s\n' "$t" "${execs:-?}" "$secs" "${cov:-?}" "$note"
done
exit $status
