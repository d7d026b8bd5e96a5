#!/bin/bash
# gen-assembly command line: same seed -> same bytes, different seed differs, bad input -> exit 2
# and no output file, a run's output is a readable assembly at p0.
# usage: gen_assembly_cli.sh GEN_ASSEMBLY BIAXIAL_LOAD
set -euo pipefail
GEN=$1
BIAX=$2
export SOURCE_DATE_EPOCH=1700000000
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
mkdir -p "$W/1" "$W/2" "$W/3"
ARGS=(-q --preset loose -n 120 --kappa 1e3 --shrink-rate 1e-2 -o a.h5)
(cd "$W/1" && "$GEN" "${ARGS[@]}" --seed 4)
(cd "$W/2" && "$GEN" "${ARGS[@]}" --seed 4)
(cd "$W/3" && "$GEN" "${ARGS[@]}" --seed 5)
cmp -s "$W/1/a.h5" "$W/2/a.h5" || { echo "FAIL: same seed, different bytes"; exit 1; }
! cmp -s "$W/1/a.h5" "$W/3/a.h5" || { echo "FAIL: different seeds, same bytes"; exit 1; }
expect_fail() {  # code, args...
  local code=$1; shift
  local rc=0
  (cd "$W" && "$GEN" -q "$@" -o bad.h5 2> err.txt) || rc=$?
  [ $rc -eq "$code" ] || { echo "FAIL: '$*' exit $rc, expected $code"; cat "$W/err.txt"; exit 1; }
  [ ! -e "$W/bad.h5" ] || { echo "FAIL: '$*' left an output file"; exit 1; }
  grep -q "gen-assembly" "$W/err.txt" || { echo "FAIL: '$*' no message"; exit 1; }
}
expect_fail 2 -n 1
expect_fail 2 --count-small 1 --count-large 0
expect_fail 2 --d-small -1
expect_fail 2 -n 100 --count-small 50
expect_fail 2 --preset medium
expect_fail 2 --gas-fraction 0.7
# FIRE seizing needs frictionless compaction: asked for with friction, a usage error naming both
expect_fail 2 -n 50 --mu-compaction 0.2 --fire-jammed 1
grep -q -- "--fire-jammed > 0 needs --mu-compaction 0" "$W/err.txt" || { echo "FAIL: FIRE with friction message"; cat "$W/err.txt"; exit 1; }
expect_fail 2 -n 50 --preset loose --fire-jammed 1
# NaN, inf and huge values (--d-large inf and 1e300 crashed the gas placement), the diameter
# ratio, negative and oversized seeds (-1 wrapped to 2^64-1), octal-looking and non-integer counts
for bad in "--d-large inf" "--d-small inf" "--d-large nan" "--d-small NaN" "--d-large 1e300" "--d-large 1.8e308" \
           "--d-large 200" "--kappa inf" "--p0 nan" "--mu -inf" "--gas-speed 1e999" "--seed -1" \
           "--seed 18446744073709551615" "--seed 1e3" "--count-small 010" "--max-steps 2.5"; do
  # shellcheck disable=SC2086
  expect_fail 2 -n 50 $bad
done
rc=0
(cd "$W" && "$GEN" -q -n 50 --d-large 1e300 -o bad.h5 2> err.txt) || rc=$?
grep -qx "gen-assembly: --d-large: must be a finite number in \[0.001, 1000\], got 1e+300" "$W/err.txt" \
  || { echo "FAIL: range message"; cat "$W/err.txt"; exit 1; }
(cd "$W" && "$GEN" -q -n 50 --seed -1 -o bad.h5 2> err.txt) || rc=$?
grep -q "gen-assembly: --seed: must be an integer in \[0, 9223372036854775807\], got -1" "$W/err.txt" \
  || { echo "FAIL: seed message"; cat "$W/err.txt"; exit 1; }
# biaxial-load on bad inputs: missing file, text file, truncated HDF5 -> exit 1, no output
for bad in missing.h5 text.h5 trunc.h5; do
  echo "not hdf5" > "$W/text.h5"
  head -c 2000 "$W/1/a.h5" > "$W/trunc.h5"
  rc=0
  (cd "$W" && "$BIAX" -q $bad -o out.h5 2> err.txt) || rc=$?
  [ $rc -eq 1 ] || { echo "FAIL: biaxial-load $bad exit $rc"; cat "$W/err.txt"; exit 1; }
  [ ! -e "$W/out.h5" ] || { echo "FAIL: biaxial-load $bad left output"; exit 1; }
done
# a LAMMPS-made specimen (shipped with the peers, if present) loads and runs: data file input
LMP=${LAMMPS_ASSEMBLY:-$(cd "$(dirname "$0")/../../.." && pwd)/shared/peers/lammps/assembly_dense_mu0.2.data}
if [ -f "$LMP" ]; then
  (cd "$W" && "$BIAX" -q "$LMP" -o lmp.h5 -I 1e-2 --eps-max 1 --eps-end 0.5 --snapshots-forward 0,1 \
     --snapshots-reverse 0.5) || { echo "FAIL: biaxial-load on the LAMMPS data file"; exit 1; }
  [ -f "$W/lmp.h5" ] && [ -f "$W/lmp.h5.xdmf" ] || { echo "FAIL: no output from the LAMMPS specimen"; exit 1; }
else
  echo "note: $LMP not found, LAMMPS input check skipped"
fi
# export to a LAMMPS data file: 2D density convention (density = m / (4/3 pi r^3) = 1.5 for a
# small disk of rho = 1) and the file is read back as input by biaxial-load
(cd "$W" && "$GEN" -q --preset loose -n 60 --seed 9 -o lx.h5 --lammps-data lx.data) || { echo "FAIL: --lammps-data"; exit 1; }
grep -q "^60 atoms" "$W/lx.data" || { echo "FAIL: LAMMPS export header"; exit 1; }
awk '/^Atoms/{a=1; next} /^Velocities/{a=0} a && NF >= 7 && $3 == 1 { if ($4 < 1.4999999 || $4 > 1.5000001) bad=1; n++ }
     END { exit (bad || n == 0) }' "$W/lx.data" || { echo "FAIL: LAMMPS export density of small disks is not 1.5"; exit 1; }
(cd "$W" && "$BIAX" -q lx.data -o lx_t.h5 -I 1e-2 --eps-max 0.5 --no-reverse --snapshots-forward 0,0.5) \
  || { echo "FAIL: biaxial-load on the exported data file"; exit 1; }
echo "PASS"
