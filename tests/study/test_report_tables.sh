#!/usr/bin/env bash
# study-report's tables load as numbers (issue 17): a small run through every tool that feeds
# study-report, then check_tables.py on its tables/ (one header row, numeric columns, README);
# the checker must also refuse a table in the former commented, blank-line-block format.
set -euo pipefail
B=$(realpath "${1:?usage: test_report_tables.sh BIN_DIR}"); here=$(dirname "$0")
T=$(mktemp -d); trap '[ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$B/gen-assembly" -q -n 50 --seed 3 -o "$T/a.h5"
"$B/biaxial-load" -q "$T/a.h5" -o "$T/t.h5" -I 1e-2 --eps-max 1 --eps-end 0.5 \
  --snapshots-forward 0,0.5,1 --snapshots-reverse 0.9,0.75,0.6 --series-every 20
"$B/topo-voids" -q "$T/t.h5" -o "$T/v.h5"
"$B/extract-micro" -q "$T/t.h5" "$T/v.h5" -o "$T/m.h5"
"$B/entropy-estimate" -q --study "$T/m.h5" "$T/m.h5" --estimators knn,plugin --bootstrap 20 \
  --cs-forward 0.5:1 --cs-reverse 0.5:0.6 -o "$T/e.json" --csv "$T/e.csv" 2>/dev/null
"$B/stationarity-test" -q --dense "$T/t.h5" "$T/t.h5" --loose "$T/t.h5" "$T/t.h5" --intervals 0:0.5,0.5:0.9 \
  --ensemble-strain 0.9 --time-window 0.3:0.9 --forward-window 0.3:0.9 --reverse-window 0.5:0.9 --bootstrap 100 \
  --entropy dense="$T/e.json" -o "$T/st.json"
"$B/study-report" -q --dense "$T/t.h5" "$T/t.h5" --loose "$T/t.h5" --dense-micro "$T/m.h5" --loose-micro "$T/m.h5" \
  --density-strains 0 1 --entropy dense="$T/e.json" --stationarity "$T/st.json" --out-dir "$T/out"
python3 "$here/check_tables.py" "$T/out/tables" qp_all.csv series_mean.csv entropy.csv hcs_reaches_zero.csv \
  snapshot_bulk.csv density_particles_stress_pressure.csv density_voids_rotation.csv || fail "tables do not load as numbers"
# the labels and the long format: both densities and phases, named; the entropy rows are the JSON's
python3 - "$T" <<'PY' || fail "table contents"
import csv, json, sys
T = sys.argv[1]
rows = list(csv.DictReader(open(f"{T}/out/tables/series_mean.csv")))
assert {r["density"] for r in rows} == {"dense", "loose"} and {r["phase"] for r in rows} == {"forward", "reverse"}, rows[:2]
assert {r["quantity"] for r in rows} == {"q_over_p", "void_ratio", "fabric_anisotropy", "coordination", "servo_error"}
# the snapshots' bulk measures: every snapshot of both phases, in the path's order, one specimen each
sb = list(csv.DictReader(open(f"{T}/out/tables/snapshot_bulk.csv")))
assert {r["quantity"] for r in sb} == {"q_over_p", "void_ratio", "fabric_anisotropy", "coordination",
                                       "coordination_rattler_free", "rattler_fraction", "sliding_fraction"}, sb[:2]
for d in ("dense", "loose"):
    z = [r for r in sb if r["density"] == d and r["quantity"] == "coordination_rattler_free"]
    got = [(r["phase"], round(float(r["strain_percent"]), 2)) for r in z]
    assert got == [("forward", 0), ("forward", 0.5), ("forward", 1), ("reverse", 0.9), ("reverse", 0.75),
                   ("reverse", 0.6)], got
    assert all(r["n"] == "1" and float(r["sd"]) == 0 and 2 < float(r["mean"]) < 6 for r in z), z
ent = list(csv.DictReader(open(f"{T}/out/tables/entropy.csv")))
res = json.load(open(f"{T}/e.json"))["results"]
r0 = next(r for r in res if r.get("H") is not None)
hit = [e for e in ent if e["quantity"] == r0["quantity"] and e["estimator"] == r0["estimator"] and e["measure"] == "H"
       and abs(float(e["strain_percent"]) - 100 * r0["strain"]) < 1e-9]
assert hit and abs(float(hit[0]["value"]) - r0["H"]) <= 1e-9 * abs(r0["H"]), (r0, hit[:1])
assert {e["density"] for e in ent} == {"dense"}
# reaches-zero: forward strains in eps11 %, reverse in % since the reversal (the largest forward eps11)
qp = [r for r in csv.DictReader(open(f"{T}/out/tables/qp_all.csv")) if r["density"] == "dense"]
rev0 = max(float(r["strain_percent"]) for r in qp if r["phase"] == "forward")
st = json.load(open(f"{T}/st.json"))["results"]["entropy_zero"]
rz = list(csv.DictReader(open(f"{T}/out/tables/hcs_reaches_zero.csv")))
checked = 0
for z in st:
    if z["reach"]["strain"] is None: continue
    want = 100 * z["reach"]["strain"] if z["phase"] == 1 else rev0 - 100 * z["reach"]["strain"]
    row = [r for r in rz if r["quantity"] == z["quantity"] and r["estimator"] == z["estimator"] and r["path"] == "whole"
           and r["phase"] == ("forward" if z["phase"] == 1 else "reverse")]
    assert len(row) == 1 and abs(float(row[0]["strain_percent"]) - want) < 1e-6, (z, row)
    checked += 1
assert checked > 0 and any(r["phase"] == "reverse" and r["strain_percent"] for r in rz) and all(r["status"] != "not_reached" or r["strain_percent"] == "" for r in rz)
# the report: short, a table of contents, provenance in its own file and linked, the matrix with its agreement
md = open(f"{T}/out/report.md").read()
assert len(md.splitlines()) < 400 and "**Contents**" in md and "(provenance.json)" in md and "```json" not in md
assert "## Strain at which H^cs reaches 0" in md and "| fwd agree |" in md
ag = [a["agree"] for a in json.load(open(f"{T}/st.json"))["results"]["entropy_zero_agreement"] if a["agree"] is not None]
assert (f"share a point for {sum(ag)} of {len(ag)} " in md) if ag else ("No quantity has two comparable families." in md)
prov = json.load(open(f"{T}/out/provenance.json"))
assert prov[-1]["tool"] == "study-report" and isinstance(prov[-1]["options"]["density-strains"], list), prov[-1]["options"]
PY
printf '# q/p\ndensity,phase,x\ndense,1,0.5\n\n\ndensity,phase,x\nloose,2,abc\n' >"$T/out/tables/old.csv"
! python3 "$here/check_tables.py" "$T/out/tables" >/dev/null || fail "checker accepts a commented table"
rm "$T/out/tables/old.csv"
# REPORT_OUT=DIR keeps the run (inputs in DIR, report in DIR/out) for test_report_html.sh
if [ -n "${REPORT_OUT:-}" ]; then cp -r "$T"/. "$REPORT_OUT"/; fi
echo "report tables: ok"
