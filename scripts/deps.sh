#!/usr/bin/env bash
# Install the Debian (bookworm) packages the toolkit needs, only those missing.
# Usage: scripts/deps.sh [build|study|test|bench|fuzz]   (default: build)
#   build: compiler, CMake and the libraries;  study: + plotting and the SVG -> PNG converter;
#   test: + what the test scripts import (numpy, h5py, meshio) and chromium (renders report.html);  bench: + peers (LAMMPS, scipy, R ks).
#   fuzz: + clang and its libFuzzer runtime (make fuzz, tests/fuzz).
set -euo pipefail
level=${1:-build}
build=(g++ cmake make pkg-config git libeigen3-dev libhwy-dev libcgal-dev libhdf5-dev hdf5-tools libcli11-dev
       nlohmann-json3-dev catch2 libnanoflann-dev libboost-dev python3)
study=(gnuplot-nox librsvg2-bin)
test=(python3-numpy python3-h5py python3-meshio chromium)  # chromium: the report.html render test only
bench=(lammps python3-scipy python3-h5py python3-matplotlib r-cran-ks r-cran-fnn valgrind time bc)
fuzz=(clang-14 libclang-rt-14-dev)
want=("${build[@]}")
case "$level" in
  build) ;;
  study) want+=("${study[@]}") ;;
  test)  want+=("${study[@]}" "${test[@]}") ;;
  bench) want+=("${study[@]}" "${test[@]}" "${bench[@]}") ;;
  fuzz)  want+=("${fuzz[@]}") ;;
  *) echo "deps.sh: unknown level '$level' (build, study, test, bench or fuzz)" >&2; exit 2 ;;
esac
missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if [ ! -r /etc/debian_version ] || ! command -v apt-get >/dev/null; then
  echo "deps.sh: this is not a Debian system; install by hand: ${missing[*]}" >&2; exit 1
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "deps.sh: missing packages and not root; run as root or: sudo apt-get install ${missing[*]}" >&2; exit 1
fi
echo "deps.sh: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq >&2
apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
