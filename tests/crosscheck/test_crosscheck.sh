#!/usr/bin/env bash
# The short cross-check against LAMMPS (issue 18): the study's first dense specimen (gen-assembly
# --preset dense --seed 1001, 676 disks), forward to eps11 = 3 % and back to 2 %, through
# biaxial-load and through LAMMPS (tests/crosscheck/in.biax.crosscheck, aligned by
# tests/bench/crosscheck.py); the paired differences toolkit - LAMMPS must lie within tolerances
# set from the specimen-to-specimen noise of those differences (README, "Cross-check against
# LAMMPS"); the same LAMMPS run paired with a deliberately misaligned toolkit run (friction 0.25
# instead of 0.5) must fail them, and be refused without --allow-mismatch.
# Skips (exit 77) with the reason when LAMMPS (lmp) or python3-h5py is missing.
# Usage: test_crosscheck.sh SOURCE_DIR BIN_DIR
set -euo pipefail
SRC=$1 BIN=$2
PY=/usr/bin/python3  # Debian's python: python3-h5py lives there
if ! command -v lmp >/dev/null; then
  echo "SKIP: LAMMPS (lmp) is not on PATH; scripts/deps.sh bench installs Debian's lammps"; exit 77
fi
if ! "$PY" -c 'import h5py, numpy' 2>/dev/null; then
  echo "SKIP: $PY lacks h5py or numpy; scripts/deps.sh test installs python3-h5py and python3-numpy"; exit 77
fi
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
XC="$PY $SRC/tests/bench/crosscheck.py"
"$BIN/gen-assembly" -q --preset dense --seed 1001 -n 676 --kappa 1e4 -o "$W/a.h5" --lammps-data "$W/a.data"
"$BIN/biaxial-load" -q "$W/a.h5" -o "$W/t.h5" --inertial-number 1e-3 --kappa 1e4 --eps-max 3 --eps-end 2 \
  --snapshots-forward 0 --snapshots-reverse 2 --series-every 1000
$XC lammps "$W/t.h5" "$W/a.data" "$W/aligned.log"
"$BIN/biaxial-load" -q "$W/a.h5" -o "$W/mu025.h5" --inertial-number 1e-3 --kappa 1e4 --eps-max 3 --eps-end 2 \
  --snapshots-forward 0 --snapshots-reverse 2 --series-every 1000 --mu 0.25
$XC pair --dense "$W/t.h5" "$W/aligned.log" --window 1:3 --reverse-window 2:2.8 --json "$W/aligned.json"
rc=0; $XC pair --dense "$W/mu025.h5" "$W/aligned.log" --window 1:3 >/dev/null 2>"$W/err" || rc=$?
[ $rc -eq 1 ] && grep -q "LAMMPS ran with other parameters than .*mu = 0.5 (the trajectory's run: 0.25)" "$W/err" \
  || { cat "$W/err"; fail "a log of other parameters was not refused (exit $rc)"; }
$XC pair --dense "$W/mu025.h5" "$W/aligned.log" --window 1:3 --reverse-window 2:2.8 --allow-mismatch \
  --json "$W/mu025.json" >/dev/null
# Tolerances: 4 x the root-mean-square paired difference of 12 dense specimens on this path: seeds
# 1001-1006 on two builds (before and after the DEM's SIMD rewrite, whose other rounding gives other
# specimens and trajectories), `make crosscheck CROSSCHECK=6 EMAX=3 EREV=2 XC_WINDOW=1:3
# XC_REVERSE=2:2.8` (README, "Cross-check against LAMMPS"). The RMS takes in the noise of the
# differences (the two engines' trajectories part chaotically, as any change of rounding makes
# them do) and the measured mean offset (e: +3e-4). Seed 1001 measured q/p +0.003, e +1.4e-4,
# Z +0.014, reverse q/p +0.045, s11 +6.5e-6; the toolkit at mu = 0.25 on it: q/p -0.082,
# e -4.3e-3, Z +0.41 (all three caught).
"$PY" - "$W/aligned.json" "$W/mu025.json" <<'EOF'
import json, sys
TOL = {  # quantity: tolerance on |toolkit - LAMMPS| (see the comment above)
    "qp_window": 0.06,    # q/p over eps11 = 1-3 %: RMS 0.015
    "e_window": 1.5e-3,   # e over 1-3 %: RMS 3.8e-4 (mean +3.0e-4, sd 2.5e-4)
    "Z_window": 0.058,    # 2C/N over 1-3 %: RMS 0.015
    "qp_reverse": 0.18,   # q/p over eps11 = 2.8-2 % of the reverse phase: RMS 0.045
    "s11_start": 2e-4,    # the export carries no tangential history: RMS 4.7e-5
    "Z_start": 1e-12,     # the same touching pairs at the start (exact export: 17 digits)
}
def rows(path):
    return {r["quantity"]: r for r in json.load(open(path))["results"]["rows"]}
ok, bad = rows(sys.argv[1]), rows(sys.argv[2])
errors = []
for q, tol in TOL.items():
    d = ok[q]["difference_mean"]
    print(f"{q}: toolkit - LAMMPS = {d:+.3g} (tolerance {tol:g})")
    if d is None or abs(d) > tol:
        errors.append(f"{q}: |{d}| > {tol}")
for who, key in (("toolkit", "toolkit_mean"), ("LAMMPS", "lammps_mean")):
    p = ok["p_held"][key]
    print(f"{who}: mean p/p0 - 1 = {p:+.3f} %")
    if abs(p) > 1.0:
        errors.append(f"{who} holds p {p:+.2f} % off p0 (servo not aligned)")
# the misaligned run must be caught by the same tolerances
caught = [q for q in ("qp_window", "e_window", "Z_window") if abs(bad[q]["difference_mean"]) > TOL[q]]
print("toolkit at mu = 0.25 - LAMMPS: " + ", ".join(f"{q} {bad[q]['difference_mean']:+.3g}" for q in ("qp_window", "e_window", "Z_window")))
print("toolkit at mu = 0.25: caught by " + (", ".join(caught) or "nothing"))
if not caught:
    errors.append("a toolkit run with mu = 0.25 passes the tolerances: the check cannot fail")
if errors:
    print("FAIL: " + "; ".join(errors)); sys.exit(1)
print("ok: the toolkit and LAMMPS agree within the noise on the short path")
EOF
