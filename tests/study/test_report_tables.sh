#!/usr/bin/env bash
# study-report's tables load as numbers (issue 17): a small run through every tool that feeds
# study-report, then check_tables.py on its tables/ (one header row, numeric columns, README);
# the checker must also refuse a table in the former commented, blank-line-block format.
set -euo pipefail
B=$(realpath "${1:?usage: test_report_tables.sh BIN_DIR}"); here=$(dirname "$0")
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$B/gen-assembly" -q -n 50 --seed 3 -o "$T/a.h5"
"$B/biaxial-load" -q "$T/a.h5" -o "$T/t.h5" -I 1e-2 --eps-max 1 --eps-end 0.5 \
  --snapshots-forward 0,0.5,1 --snapshots-reverse 0.75 --series-every 20
"$B/topo-voids" -q "$T/t.h5" -o "$T/v.h5"
"$B/extract-micro" -q "$T/t.h5" "$T/v.h5" -o "$T/m.h5"
"$B/entropy-estimate" -q --study "$T/m.h5" "$T/m.h5" --estimators knn,plugin --bootstrap 20 \
  --cs-forward 0.5:1 --cs-reverse 0.5:0.8 -o "$T/e.json" 2>/dev/null
"$B/stationarity-test" -q --dense "$T/t.h5" "$T/t.h5" --loose "$T/t.h5" "$T/t.h5" --intervals 0:0.5,0.5:0.9 \
  --ensemble-strain 0.9 --time-window 0.3:0.9 --forward-window 0.3:0.9 --reverse-window 0.5:0.9 --bootstrap 100 -o "$T/st.json"
"$B/study-report" -q --dense "$T/t.h5" "$T/t.h5" --loose "$T/t.h5" --dense-micro "$T/m.h5" --loose-micro "$T/m.h5" \
  --density-strains 0 1 --entropy dense="$T/e.json" --stationarity "$T/st.json" --out-dir "$T/out"
python3 "$here/check_tables.py" "$T/out/tables" qp_all.csv series_mean.csv entropy.csv \
  density_particles_stress_pressure.csv density_voids_rotation.csv || fail "tables do not load as numbers"
# the labels and the long format: both densities and phases, named; the entropy rows are the JSON's
python3 - "$T" <<'PY' || fail "table contents"
import csv, json, sys
T = sys.argv[1]
rows = list(csv.DictReader(open(f"{T}/out/tables/series_mean.csv")))
assert {r["density"] for r in rows} == {"dense", "loose"} and {r["phase"] for r in rows} == {"forward", "reverse"}, rows[:2]
assert {r["quantity"] for r in rows} == {"q_over_p", "void_ratio", "fabric_anisotropy", "coordination", "servo_error"}
ent = list(csv.DictReader(open(f"{T}/out/tables/entropy.csv")))
res = json.load(open(f"{T}/e.json"))["results"]
r0 = next(r for r in res if r.get("H") is not None)
hit = [e for e in ent if e["quantity"] == r0["quantity"] and e["estimator"] == r0["estimator"] and e["measure"] == "H"
       and abs(float(e["strain_percent"]) - 100 * r0["strain"]) < 1e-9]
assert hit and abs(float(hit[0]["value"]) - r0["H"]) <= 1e-9 * abs(r0["H"]), (r0, hit[:1])
assert {e["density"] for e in ent} == {"dense"}
PY
printf '# q/p\ndensity,phase,x\ndense,1,0.5\n\n\ndensity,phase,x\nloose,2,abc\n' >"$T/out/tables/old.csv"
! python3 "$here/check_tables.py" "$T/out/tables" >/dev/null || fail "checker accepts a commented table"
echo "report tables: ok"
