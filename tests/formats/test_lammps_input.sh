#!/usr/bin/env bash
# biaxial-load recognises a LAMMPS data file by content (no HDF5 signature), whatever its name
# (LAMMPS's own `data.NAME`), and states the pre-settling applied to it: a progress line, and
# /parameters/biaxial-load {input_format, presettle_steps}. A file that is neither gets one clear
# error naming both formats.
# Usage: test_lammps_input.sh BIN_DIR LAMMPS_DATA_FILE
set -uo pipefail
B=$1 LMP=$2
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cp "$LMP" "$W/data.assembly"
(cd "$W" && "$B/biaxial-load" data.assembly -o t.h5 -I 1e-2 --eps-max 0.2 --no-reverse \
   --snapshots-forward 0,0.2 --series-every 500 2>err.txt) || { cat "$W/err.txt"; fail "data.assembly was not read"; }
grep -Eq '^biaxial-load: t\.h5: pre-settled [1-9][0-9]* steps at p0 before loading \(LAMMPS data: no contact history\)' "$W/err.txt" \
  || { cat "$W/err.txt"; fail "no pre-settling progress line"; }
steps=$(sed -n 's/^biaxial-load: t\.h5: pre-settled \([0-9]*\) steps.*/\1/p' "$W/err.txt")
par=$(h5dump -y -w 0 -d /parameters/biaxial-load "$W/t.h5")  # the JSON text, one line
grep -q "\"presettle_steps\":$steps[,}]" <<<"$par" || fail "/parameters/biaxial-load lacks presettle_steps $steps"
grep -q '"input_format":"LAMMPS data (atom_style sphere, 2D)"' <<<"$par" || fail "/parameters/biaxial-load lacks input_format"
# neither HDF5 nor LAMMPS data: one message naming both, exit 1, no output
printf '{"schema": "x/1"}\n' >"$W/e.json"
rc=0; "$B/biaxial-load" -q "$W/e.json" -o "$W/u.h5" 2>"$W/err2.txt" || rc=$?
[ $rc -eq 1 ] || fail "e.json: exit $rc"
grep -Eq '^biaxial-load: .*e\.json: not an HDF5 file, nor a LAMMPS data file \(.+\)$' "$W/err2.txt" || { cat "$W/err2.txt"; fail "e.json message"; }
[ ! -e "$W/u.h5" ] || fail "output left behind"
echo "ok: data.assembly read by content, pre-settled $steps steps (stated)"
