#!/bin/bash
# Entropy benchmark (not in ctest): bias, RMSE, time vs N, gran::entropy vs scipy / ks / FNN on
# the same seeded samples in one run.  Usage: tests/bench/entropy_bench.sh [BUILD_DIR] [--quick]
# Needs: python3-scipy, r-cran-ks, r-cran-fnn; builds entropy_bench_run in BUILD_DIR.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build-entropy}
shift || true
cmake --build "$build" --target entropy_bench_run -j1 > /dev/null
Rscript -e 'suppressMessages({library(ks); library(FNN)})' || { echo "R ks/FNN missing" >&2; exit 1; }
exec /usr/bin/python3 "$here/entropy_bench.py" "$build/bin" "$@"
