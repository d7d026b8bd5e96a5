#!/usr/bin/env bash
# stationarity-test on hand-made entropy tables: the strain at which H^cs reaches 0 (final
# covering run, bracket, snapshots without a CI), the agreement between families, bad input.
set -euo pipefail
tool=$1
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
python3 - "$tmp/e.json" <<'PY'
import json, sys
rows = []
def curve(q, est, ph, pts):
    for e, lo, hi in pts:
        rows.append({"quantity": q, "estimator": est, "phase": ph, "strain": e, "H_cs": 0.5 * (lo + hi) if lo is not None else -1.0,
                     "H_cs_ci": None if lo is None else [lo, hi]})
fw = [0.01, 0.05, 0.10, 0.15, 0.20, 0.25]
# knn: single touch at 5 %, excluded at 10 %, covered from 15 % on -> 0.15, bracket (0.10, 0.15]
curve("contacts/force", "knn", 1, zip(fw, [-2, -0.3, -0.4, -0.1, -0.05, -0.02], [-1, 0.01, -0.05, 0.02, 0.03, 0.01]))
# binning: covered from 10 % on -> 0.10, bracket (0.05, 0.10]: shares no point with knn's
curve("contacts/force", "binning", 1, zip(fw, [-2, -0.3, -0.1, -0.1, -0.05, -0.02], [-1, -0.01, 0.05, 0.02, 0.03, 0.01]))
# reverse path (decreasing eps11): covered from 3 % on; the 4 % snapshot has no CI (skipped)
rv = [0.05, 0.04, 0.03, 0.02, 0.01]
curve("contacts/force", "knn", 2, zip(rv, [-1, None, -0.1, -0.1, -0.1], [-0.5, None, 0.1, 0.1, 0.1]))
curve("contacts/force", "binning", 2, zip(rv, [-1, -0.2, -0.1, -0.1, -0.1], [-0.5, 0.1, 0.1, 0.1, 0.1]))
# never reached: the last snapshot excludes 0
curve("voids/rotation", "knn", 1, zip(fw, [-1, -0.1, -0.1, -0.1, -0.1, -0.2], [-0.5, 0.1, 0.1, 0.1, 0.1, -0.1]))
# KL = inf at every snapshot: H_cs null; the curve still gets a row, not reached, all counted
for e in fw: rows.append({"quantity": "contacts/journal", "estimator": "plugin", "phase": 1, "strain": e, "H_cs": None, "H_cs_ci": None})
# reached only inside the q^cs window (forward 20-25 %): flagged
curve("voids/shear", "knn", 1, zip(fw, [-1, -1, -1, -1, -0.1, -0.1], [-0.5, -0.5, -0.5, -0.5, 0.1, 0.1]))
qcs = {"forward": {"frames": [{"specimen": 0, "frame": 4, "nominal_strain_pct": 20, "recorded_strain_pct": 20.0},
                              {"specimen": 0, "frame": 5, "nominal_strain_pct": 25, "recorded_strain_pct": 25.0}]}}
json.dump({"schema": "entropy-estimate/1", "parameters": {"resolved": {"q_cs_frames": qcs}}, "results": rows}, open(sys.argv[1], "w"))
PY
"$tool" -q --entropy "dense=$tmp/e.json" -o "$tmp/st.json" || fail "exit $? on a valid entropy table"
python3 - "$tmp/st.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["results"]
z = {(x["quantity"], x["estimator"], x["phase"]): x for x in r["entropy_zero"]}
k = z[("contacts/force", "knn", 1)]
assert k["density"] == "dense", k
assert k["strain_H_cs_zero"] == 0.15 and k["reach"]["bracket"] == [0.10, 0.15], k
assert k["reach"]["first_touch"] == 0.05 and k["reach"]["covering_snapshots"] == 3, k
assert z[("contacts/force", "binning", 1)]["reach"]["bracket"] == [0.05, 0.10]
kr = z[("contacts/force", "knn", 2)]["reach"]
assert kr["strain"] == 0.03 and kr["bracket"] == [0.05, 0.03] and kr["snapshots_without_ci"] == 1, kr
assert z[("contacts/force", "binning", 2)]["reach"]["bracket"] == [0.05, 0.04]
assert z[("voids/rotation", "knn", 1)]["strain_H_cs_zero"] is None
assert z[("voids/shear", "knn", 1)]["reach"]["in_reference_window"] is True
# before the q^cs window (forward: below 20 %): voids/shear never reaches 0, contacts/force at 15 %
assert z[("voids/shear", "knn", 1)]["reach_before_reference"]["strain"] is None
assert z[("contacts/force", "knn", 1)]["reach_before_reference"]["bracket"] == [0.10, 0.15]
assert z[("contacts/force", "knn", 1)]["reach_before_reference"]["snapshots"] == 4
assert z[("contacts/force", "knn", 1)]["reach"]["in_reference_window"] is False
j = z[("contacts/journal", "plugin", 1)]["reach"]
assert j["strain"] is None and j["snapshots"] == 0 and j["snapshots_without_ci"] == 6, j
a = {(x["quantity"], x["phase"]): x for x in r["entropy_zero_agreement"]}
assert a[("contacts/force", 1)]["agree"] is False and a[("contacts/force", 1)]["strain_range"] == [0.10, 0.15]
# reverse: brackets (5, 3] and (5, 4] share (5, 4]
assert a[("contacts/force", 2)]["agree"] is True and a[("contacts/force", 2)]["common_bracket"] == [0.05, 0.04]
assert a[("voids/rotation", 1)]["agree"] is None  # one family only
assert "convergence" not in r and "dense" not in r
PY
# a second file under the same label adds families; the same family twice is an error
python3 - "$tmp/e.json" "$tmp/e2.json" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))
e["results"] = [dict(r, estimator="spacing") for r in e["results"] if r["quantity"] == "voids/rotation"]
json.dump(e, open(sys.argv[2], "w"))
PY
"$tool" -q --entropy "dense=$tmp/e.json" "dense=$tmp/e2.json" -o "$tmp/st2.json" || fail "two files of one label"
python3 -c "
import json, sys
a = {(x['quantity'], x['phase']): x for x in json.load(open(sys.argv[1]))['results']['entropy_zero_agreement']}
assert a[('voids/rotation', 1)]['families'] == 2 and a[('voids/rotation', 1)]['agree'] is True, a[('voids/rotation', 1)]
" "$tmp/st2.json" || fail "families of two files not compared"
set +e
cp "$tmp/e.json" "$tmp/e3.json"
"$tool" -q --entropy "dense=$tmp/e.json" "dense=$tmp/e3.json" -o "$tmp/st3.json" 2> "$tmp/err"; rc=$?
set -e
[ "$rc" -eq 1 ] && grep -q "is also in" "$tmp/err" || fail "the same family twice under one label: exit $rc, $(cat "$tmp/err")"
# bad input: a clear error naming the file, exit 1, no output file
echo '{"results": 3}' > "$tmp/bad.json"
set +e
"$tool" -q --entropy "$tmp/bad.json" -o "$tmp/out.json" 2> "$tmp/err"; rc=$?
set -e
[ "$rc" -eq 1 ] || fail "bad entropy table: exit $rc, expected 1"
grep -q "bad.json: not an entropy-estimate output" "$tmp/err" || fail "unclear error: $(cat "$tmp/err")"
[ ! -e "$tmp/out.json" ] || fail "a failed run left an output file"
set +e
"$tool" -q -o "$tmp/out.json" 2> "$tmp/err"; rc=$?
set -e
[ "$rc" -eq 2 ] || fail "no inputs: exit $rc, expected 2"
echo "stationarity-test tool: all checks passed"
