#!/bin/bash
# CI coverage of every estimator family, normal-t vs quantile intervals from the same replicates.
# Usage: tests/bench/ci_coverage.sh [BUILD_DIR] [T=100] [N=1000] [R=20]   (prints a markdown table)
set -euo pipefail
build=${1:-build}
cmake --build "$build" --target ci_coverage -j2 > /dev/null
exec "$build/bin/ci_coverage" "${2:-100}" "${3:-1000}" "${4:-20}"
