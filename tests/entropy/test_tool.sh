#!/bin/bash
# Shell tests of entropy-estimate: worked checks, JSON/CSV shape, errors (exit codes, no half file).
set -u
TOOL=$1
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
PY=/usr/bin/python3

# worked checks of study.md s.5 on integers 1..10
for i in $(seq 100); do echo 7; done > "$T/all7.txt"
( for i in $(seq 50); do echo 6; done; for i in $(seq 50); do echo 8; done ) > "$T/half.txt"
( for r in $(seq 10); do seq 10; done ) > "$T/uni.txt"
hu() { "$TOOL" -q --samples "$1" --discrete --box 1:10 --bootstrap 0 | $PY -c "import json,sys; print('%.3f' % json.load(sys.stdin)['results'][0]['H_u'])"; }
check "all 7s -> H^u = -2.303" '[ "$(hu $T/all7.txt)" = "-2.303" ]'
check "half 6s half 8s -> -1.609" '[ "$(hu $T/half.txt)" = "-1.609" ]'
check "uniform -> 0" '[ "$(hu $T/uni.txt)" = "0.000" -o "$(hu $T/uni.txt)" = "-0.000" ]'

# continuous: all families, CSV + JSON, stdin
$PY -c "
import numpy as np; r=np.random.default_rng(5)
np.savetxt('$T/g.csv', r.standard_normal((3000,1)), delimiter=',', header='x', comments='')
np.savetxt('$T/q.txt', 2*r.standard_normal((3000,1)))"
"$TOOL" -q --samples - --reference "$T/q.txt" --box=-20:20 --open 0 --bootstrap 10 -o "$T/o.json" --csv "$T/o.csv" < "$T/g.csv"
check "exit 0 and JSON schema" '[ $? -eq 0 ] && $PY -c "import json; d=json.load(open(\"$T/o.json\")); assert d[\"schema\"]==\"entropy-estimate/1\" and d[\"provenance\"] and d[\"parameters\"]"'
check "every continuous family within 0.05 of 0.5 ln(2 pi e)" '$PY -c "
import json,math; d=json.load(open(\"$T/o.json\")); H0=0.5*math.log(2*math.pi*math.e)
got={r[\"estimator\"]:r[\"H\"] for r in d[\"results\"] if r[\"H\"] is not None}
assert set(got)=={\"binning\",\"kde\",\"spacing\",\"voronoi\",\"knn\"}, got
assert all(abs(v-H0)<0.05 for v in got.values()), got"'
check "H^cs = -KL(N(0,1)||N(0,4)) = -0.318 within 0.05 (kde, knn, voronoi)" '$PY -c "
import json,math; d=json.load(open(\"$T/o.json\")); kl=math.log(2)+1/8-0.5
for r in d[\"results\"]:
  if r[\"estimator\"] in (\"kde\",\"knn\",\"voronoi\"): assert abs(r[\"H_cs\"]+kl)<0.05, r
  if r[\"H\"] is not None: assert r[\"H_ci\"][0] < r[\"H_ci\"][1]"'
check "CSV has a header and 6 rows" '[ $(wc -l < "$T/o.csv") -eq 7 ] && head -1 "$T/o.csv" | grep -q "^quantity,snapshot,phase,strain,N,estimator,H,H_u,H_cs"'
# same seed -> same bytes: two runs with identical arguments give byte-identical JSON and CSV
# (provenance times fixed by SOURCE_DATE_EPOCH; no wall-clock values unless --timings)
same() {
  SOURCE_DATE_EPOCH=1700000000 "$TOOL" -q --samples "$T/g.csv" --reference "$T/q.txt" --box=-20:20 --open 0 --bootstrap 10 \
    --estimators binning,kde,spacing,knn -o "$T/s.json" --csv "$T/s.csv" "$@"
}
same; rc1=$?
[ $rc1 -eq 0 ] && mv "$T/s.json" "$T/s1.json" && mv "$T/s.csv" "$T/s1.csv"
same; rc2=$?
check "same seed -> same bytes (JSON and CSV, two runs, both exit 0)" '[ $rc1 -eq 0 ] && [ $rc2 -eq 0 ] && cmp -s "$T/s.json" "$T/s1.json" && cmp -s "$T/s.csv" "$T/s1.csv"'
check "default output has no time_s (JSON key, CSV column)" '! grep -q time_s "$T/s.json" && ! head -1 "$T/s.csv" | grep -q time_s'
same --timings
check "--timings adds time_s (JSON number >= 0, CSV column before flag)" '$PY -c "
import json,csv; d=json.load(open(\"$T/s.json\"))[\"results\"]
assert all(isinstance(r[\"time_s\"], float) and r[\"time_s\"] >= 0 for r in d), d
rows=list(csv.DictReader(open(\"$T/s.csv\"))); h=list(rows[0].keys())
assert h[-2:]==[\"time_s\",\"flag\"] and all(float(r[\"time_s\"]) >= 0 for r in rows), h"'

# errors: NaN -> exit 1, message, no output file
printf "1.0\nnan\n2.0\n3.5\n" > "$T/nan.txt"
"$TOOL" -q --samples "$T/nan.txt" --estimators knn -o "$T/bad.json" 2> "$T/err"; rc=$?
check "NaN input: exit 1 with a clear message, no file" '[ $rc -eq 1 ] && grep -q "non-finite" "$T/err" && [ ! -e "$T/bad.json" ]'
"$TOOL" -q --samples "$T/all7.txt" --estimators knn,kde -o "$T/bad.json" 2> "$T/err"; rc=$?
check "integer data to continuous estimators: exit 1, says why" '[ $rc -eq 1 ] && grep -q "integer" "$T/err" && [ ! -e "$T/bad.json" ]'
"$TOOL" -q --samples "$T/g.csv" --box 1:2:3 > /dev/null 2> "$T/err"; rc=$?
check "bad --box: usage error exit 2" '[ $rc -eq 2 ]'
# values outside Omega reported, H^u flagged null with the reason
"$TOOL" -q --samples "$T/g.csv" --box=-1:1 --estimators knn --bootstrap 0 -o "$T/out.json" 2>/dev/null
check "values outside Omega reported, H^u null + flag" '$PY -c "
import json; r=json.load(open(\"$T/out.json\"))[\"results\"][0]
assert r[\"outside_omega\"]>500 and r[\"H_u\"] is None and \"outside Omega\" in r[\"flags\"][\"H_u\"] and r[\"H\"] is not None"'
# study mode on synthetic micro files (h5py): 3 specimens x 4 frames, pooled per frame
$PY - "$T" <<'PYEOF'
import sys, json, numpy as np, h5py
T = sys.argv[1]
for s in range(3):
    r = np.random.default_rng(100 + s)
    with h5py.File(f"{T}/micro-{s}.h5", "w") as f:
        g = f.create_group("micro")
        g["phase"] = np.array([1, 1, 1, 1], dtype=np.int32)
        g["strain"] = np.array([[0.0, 0], [0.1, 0], [0.26, 0], [0.30, 0]])
        g["has_movements"] = np.ones(4, dtype=np.int32)
        n = 400
        g["particles/offset"] = np.arange(5, dtype=np.int64) * n
        # coordination: frame 0 all 4s (ordered), later frames 3..6 uniformly
        coord = np.concatenate([np.full(n, 4)] + [r.integers(3, 7, n) for _ in range(3)]).astype(np.int32)
        g["particles/coordination"] = coord
        g["particles/velocity_x"] = r.standard_normal(4 * n)
        g["particles/velocity_y"] = r.standard_normal(4 * n) * 2
        g["contacts/offset"] = np.arange(5, dtype=np.int64) * n
        g["contacts/orientation"] = r.uniform(0, np.pi, 4 * n)
        g.attrs["joints"] = json.dumps({"particles/velocity": ["velocity_x", "velocity_y"]})
PYEOF
"$TOOL" -q --study "$T"/micro-0.h5 "$T"/micro-1.h5 "$T"/micro-2.h5 \
  --quantities particles/coordination,contacts/orientation,particles/velocity \
  --estimators plugin,kde,knn --bootstrap 5 -o "$T/study.json" --csv "$T/study.csv"
check "study mode: exit 0" '[ $? -eq 0 ]'
check "study: pooled N, worked H^u, periodic orientation, joint, H^cs ~ 0 in the window" '$PY -c "
import json, math; d = json.load(open(\"$T/study.json\"))
R = {(r[\"quantity\"], r[\"snapshot\"], r[\"estimator\"]): r for r in d[\"results\"]}
c0 = R[(\"particles/coordination\", 0, \"plugin\")]
assert c0[\"N\"] == 1200 and abs(c0[\"H\"]) < 1e-12 and abs(c0[\"H_u\"] + math.log(11)) < 1e-9, c0
assert abs(c0[\"H_cs\"] + math.log(4)) < 0.12, c0  # q(4) = 1/4 +- 0.009 in 2400 draws
c2 = R[(\"particles/coordination\", 2, \"plugin\")]
assert abs(c2[\"H\"] - math.log(4)) < 0.01 and abs(c2[\"H_cs\"]) < 0.01, c2
o = R[(\"contacts/orientation\", 1, \"kde\")]
assert abs(o[\"H_u\"]) < 0.03, o
j = R[(\"particles/velocity\", 3, \"knn\")]
assert j[\"joint\"] == [\"velocity_x\", \"velocity_y\"] and abs(j[\"H\"] - (math.log(2*math.pi*math.e) + math.log(2))) < 0.1, j
assert abs(j[\"H_cs\"]) < 0.05 and j[\"strain\"] == 0.30 and j[\"H_cs_ci\"] is not None
fw = d[\"parameters\"][\"resolved\"][\"q_cs_frames\"][\"forward\"]
assert [(f[\"specimen\"], f[\"frame\"]) for f in fw[\"frames\"]] == [(s, k) for s in range(3) for k in (2, 3)], fw
assert \"rows (fallback)\" == d[\"parameters\"][\"resolved\"][\"ci_resampling\"][\"unit\"]
assert \"specimens < 6\" in j[\"flags\"][\"ci\"], j"'
# q^cs windows by nominal strain, specimen CIs, boxes from the data: 6 specimens whose snapshots
# overshoot their requests as biaxial-load's do (30 % recorded as 30.00003 %, 1 % as 0.99994 %)
$PY - "$T" <<'PYEOF'
import sys, json, numpy as np, h5py
T = sys.argv[1]
for s in range(6):
    r = np.random.default_rng(200 + s)
    with h5py.File(f"{T}/cs-{s}.h5", "w") as f:
        g = f.create_group("micro")
        g["phase"] = np.array([1, 1, 1, 1, 2, 2, 2], dtype=np.int32)
        g["strain"] = np.array([[0.0, 0], [0.2000002, 0], [0.2500003, 0], [0.3000003, 0], [0.0800000, 0], [0.0499996, 0], [0.0099994, 0]])
        g["has_movements"] = np.array([1, 1, 1, 1, 1, 1, 0], dtype=np.int32)
        n = 300
        g["particles/offset"] = np.arange(8, dtype=np.int64) * n
        spin = r.standard_normal(7 * n) * 50
        spin[3 * n + 5] = 400.0 + s  # beyond the stated +-100
        spin[6 * n:] = np.nan         # no movements in the last frame
        g["particles/spin"] = spin
        g["particles/coordination"] = r.integers(3, 7, 7 * n).astype(np.int32)
PYEOF
CS="$T/cs-0.h5 $T/cs-1.h5 $T/cs-2.h5 $T/cs-3.h5 $T/cs-4.h5 $T/cs-5.h5"
"$TOOL" -q --boxes-from $CS -o "$T/boxes.json"
check "--boxes-from: exit 0, spin box = pooled range padded by 5 %, coordination stated box kept" '$PY -c "
import json, h5py, numpy as np
b = json.load(open(\"$T/boxes.json\")); assert b[\"schema\"] == \"entropy-boxes/1\"
v = np.concatenate([h5py.File(\"$T/cs-%d.h5\" % s)[\"micro/particles/spin\"][:1800] for s in range(6)])
lo, hi = v.min(), v.max(); w = hi - lo
a = b[\"results\"][\"boxes\"][\"particles/spin\"][0]
assert a[\"kind\"] == \"open\" and abs(a[\"lo\"] - (lo - 0.05 * w)) < 1e-9 and abs(a[\"hi\"] - (hi + 0.05 * w)) < 1e-9, a
assert a[\"data_max\"] == 405.0 and a[\"n\"] == 6 * 1800, a
c = b[\"results\"][\"boxes\"][\"particles/coordination\"][0]
assert (c[\"lo\"], c[\"hi\"], c[\"kind\"]) == (2, 12, \"bounded\"), c"'
"$TOOL" -q --study $CS --quantities particles/spin,particles/coordination --estimators plugin,knn --bootstrap 8 \
  --boxes "$T/boxes.json" -o "$T/cs.json" 2>"$T/cs.err"
check "q^cs by nominal strain: 25 and 30.00003 (forward), 5 and 0.99994 (reverse) of every specimen; no warning" '$PY -c "
import json; d = json.load(open(\"$T/cs.json\")); q = d[\"parameters\"][\"resolved\"][\"q_cs_frames\"]
f = q[\"forward\"][\"frames\"]; r = q[\"reverse\"][\"frames\"]
assert [(x[\"specimen\"], x[\"frame\"]) for x in f] == [(s, k) for s in range(6) for k in (2, 3)], f
assert [x[\"nominal_strain_pct\"] for x in f[:2]] == [25.0, 30.0] and abs(f[1][\"recorded_strain_pct\"] - 30.00003) < 1e-9, f
assert [(x[\"frame\"], x[\"nominal_strain_pct\"]) for x in r[:2]] == [(5, 5.0), (6, 1.0)], r
assert \"warning\" not in q[\"forward\"] and \"warning\" not in q[\"reverse\"]"' 
check "no warning on stderr for two-snapshot windows" '! grep -q warning "$T/cs.err"'
check "study CIs resample specimens (6), boxes recorded, spin H^u defined with the data box" '$PY -c "
import json; d = json.load(open(\"$T/cs.json\")); res = d[\"parameters\"][\"resolved\"]
assert res[\"ci_resampling\"][\"unit\"] == \"specimens\" and res[\"ci_resampling\"][\"specimens\"] == 6
assert res[\"boxes\"][\"source\"].endswith(\"boxes.json\") and res[\"boxes\"][\"omega\"][\"particles/spin\"][0][\"kind\"] == \"open\"
R = [r for r in d[\"results\"] if r[\"quantity\"] == \"particles/spin\"]
assert all(r[\"H_u\"] is not None and r[\"outside_omega\"] == 0 for r in R), R
assert all(\"specimen subsampling 3 of 6\" in r[\"ci_method\"] and \"5 df\" in r[\"ci_method\"] for r in R if r[\"H_ci\"]), R
assert all(r[\"snapshot\"] != 6 for r in R)  # no movements there
c = [r for r in d[\"results\"] if r[\"quantity\"] == \"particles/coordination\"]
assert all(\"specimen bootstrap 6 of 6\" in r[\"ci_method\"] for r in c), c[0]"'
"$TOOL" -q --study $CS --quantities particles/spin --estimators knn --bootstrap 0 -o "$T/cs0.json"
check "without --boxes the stated +-100 leaves spin rows outside Omega (H^u null)" '$PY -c "
import json; R = [r for r in json.load(open(\"$T/cs0.json\"))[\"results\"] if r[\"snapshot\"] == 3]
assert R[0][\"H_u\"] is None and R[0][\"outside_omega\"] >= 6, R"'
"$TOOL" -q --study $CS --quantities particles/coordination --estimators plugin --bootstrap 8 --ci-resampling rows \
  --cs-forward 30:30 -o "$T/cs1.json" 2>"$T/cs1.err"; rc=$?
check "a one-snapshot window warns (stderr, even with -q; and in the JSON); --ci-resampling rows" '[ $rc -eq 0 ] && grep -q "warning: --cs-forward 30:30 selects 1 snapshot" "$T/cs1.err" && $PY -c "
import json; d = json.load(open(\"$T/cs1.json\")); q = d[\"parameters\"][\"resolved\"]
assert \"selects 1 snapshot\" in q[\"q_cs_frames\"][\"forward\"][\"warning\"] and q[\"ci_resampling\"][\"unit\"] == \"rows\"
assert all(\"specimen\" not in r[\"ci_method\"] and \"ci\" not in r[\"flags\"] for r in d[\"results\"])"'
echo '{"schema": "entropy-boxes/1", "results": {"boxes": {"particles/spin": [{"lo": 1, "hi": 0, "kind": "open"}]}}}' > "$T/badbox.json"
"$TOOL" -q --study $CS --quantities particles/spin --estimators knn --boxes "$T/badbox.json" -o "$T/bb.json" 2>"$T/bb.err"; rc=$?
check "bad boxes file: exit 1, names the file, no output" '[ $rc -eq 1 ] && grep -q "badbox.json" "$T/bb.err" && [ ! -e "$T/bb.json" ]'
"$TOOL" -q --study $CS --boxes-from $CS -o "$T/two.json" 2>/dev/null; rc=$?
check "--study with --boxes-from: usage error exit 2" '[ $rc -eq 2 ] && [ ! -e "$T/two.json" ]'
"$TOOL" -q --study "$T"/micro-0.h5 "$T"/micro-1.h5 "$T"/micro-2.h5 --quantities particles/velocity \
  --estimators knn --bootstrap 0 --knn-pooled-neighbours -o "$T/pooled.json"
check "study kNN: leave-specimen-out by default, --knn-pooled-neighbours gives the pooled estimator" '$PY -c "
import json
a = [r for r in json.load(open(\"$T/study.json\"))[\"results\"] if r[\"estimator\"] == \"knn\" and r[\"quantity\"] == \"particles/velocity\"]
b = json.load(open(\"$T/pooled.json\"))[\"results\"]
assert all(\"leave-specimen-out\" in r[\"variant\"] for r in a) and all(\"leave-specimen-out\" not in r[\"variant\"] for r in b), (a[0][\"variant\"], b[0][\"variant\"])
assert all(r[\"H\"] != s[\"H\"] and abs(r[\"H\"] - s[\"H\"]) < 0.1 for r, s in zip(a, b)), [(r[\"H\"], s[\"H\"]) for r, s in zip(a, b)]"'
check "study: plugin H^cs = -(delete-a-specimen jackknife of the plug-in KL), recomputed by hand from the files" '$PY - "$T" <<"PYEOF"
import sys, json, math, numpy as np, h5py
T = sys.argv[1]
def frame(k, specs):
    return np.concatenate([h5py.File(f"{T}/micro-{s}.h5")["micro/particles/coordination"][400 * k:400 * (k + 1)] for s in specs])
def kl(p, q):
    return sum(np.mean(p == s) * math.log(np.mean(p == s) / np.mean(q == s)) for s in np.unique(p))
def both(specs):
    return frame(2, specs), np.concatenate([frame(2, specs), frame(3, specs)])
full = kl(*both(range(3)))
loo = [kl(*both([t for t in range(3) if t != g])) for g in range(3)]
jack = 3 * full - 2 * sum(loo) / 3
p, q = both(range(3)); N, M = len(p), len(q)  # the first-order formula, reported in the note
first = full - (len(np.unique(p)) - 1) / (2 * N) - sum(np.mean(p == s) * (1 - np.mean(q == s)) / (2 * M * np.mean(q == s)) for s in np.unique(p))
r = [r for r in json.load(open(f"{T}/study.json"))["results"] if r["quantity"] == "particles/coordination" and r["snapshot"] == 2][0]
assert abs(r["H_cs"] + jack) < 1e-9 and abs(jack - full) > 1e-4 and r["H_cs_unsupported_mass"] == 0, (r["H_cs"], jack, full)
assert "jackknife (first-order formula: %.6g" % -first in r["note"], (r["note"], first)
PYEOF'
# issue 14: typos are usage errors naming the unknown and the valid names; --discrete does not
# silently replace the families asked for
for e in knn,kdee foo; do
  "$TOOL" -q --samples "$T/g.csv" --estimators $e -o "$T/typo.json" 2> "$T/err"; rc=$?
  check "--estimators $e: exit 2 naming it and the valid ones, no file" '[ $rc -eq 2 ] && grep -q "unknown estimator" "$T/err" && grep -q "plugin, binning, kde, spacing, voronoi, knn" "$T/err" && [ ! -e "$T/typo.json" ]'
done
"$TOOL" -q --samples "$T/all7.txt" --discrete --estimators knn -o "$T/typo.json" 2> "$T/err"; rc=$?
check "--discrete --estimators knn: exit 2, says so" '[ $rc -eq 2 ] && grep -q "discrete" "$T/err" && [ ! -e "$T/typo.json" ]'
# discrete H^cs with a state unseen in the reference: finite, hand-computed, mass reported
printf "1\n1\n1\n2\n3\n3\n" > "$T/dp.txt"; printf "1\n1\n2\n2\n4\n4\n4\n4\n" > "$T/dq.txt"
"$TOOL" -q --samples "$T/dp.txt" --reference "$T/dq.txt" --discrete --bootstrap 0 -o "$T/d.json"
check "discrete H^cs, unseen state: -(3/4 ln 3 - 0.3125), unseen mass 1/3" '$PY -c "
import json, math; r = json.load(open(\"$T/d.json\"))[\"results\"][0]
assert abs(r[\"H_cs\"] + 0.75 * math.log(3) - 0.3125) < 1e-12 and abs(r[\"H_cs_unsupported_mass\"] - 1/3) < 1e-12, r"'
# a --box is the support (bounded) unless --open: uniform sample on the box -> H^u ~ 0
$PY -c "
import numpy as np; np.savetxt('$T/u2.txt', np.random.default_rng(9).uniform(0, 1, (3000, 2)))"
"$TOOL" -q --samples "$T/u2.txt" --box 0:1,0:1 --estimators binning,kde,voronoi,knn --bootstrap 0 -o "$T/ub.json"
"$TOOL" -q --samples "$T/u2.txt" --box 0:1,0:1 --open 0,1 --estimators kde,voronoi --bootstrap 0 -o "$T/uo.json"
check "--box is the support: H^u within 0.05 of 0 (kde, voronoi +0.1 with --open)" '$PY -c "
import json; b = json.load(open(\"$T/ub.json\"))[\"results\"]; o = json.load(open(\"$T/uo.json\"))[\"results\"]
assert all(abs(r[\"H_u\"]) < 0.05 for r in b), b
assert all(r[\"H_u\"] > 0.08 for r in o), o"'
"$TOOL" -q --samples "$T/u2.txt" --box 0:1,0:1 --open 0 --periodic 0 -o "$T/x.json" 2>/dev/null; rc=$?
check "--open and --periodic on one column: usage error" '[ $rc -eq 2 ]'
# N = 5: no CI -> flagged; degenerate samples refused by binning too
printf "0.1\n0.7\n-0.3\n1.2\n0.4\n" > "$T/five.txt"
"$TOOL" -q --samples "$T/five.txt" --estimators kde,spacing,voronoi -o "$T/five.json"
check "N = 5: kde, spacing, voronoi flagged (no CI)" '$PY -c "
import json; R = json.load(open(\"$T/five.json\"))[\"results\"]
assert len(R) == 3 and all(r[\"H\"] is not None and r[\"H_ci\"] is None and \"no CI\" in r[\"flags\"][\"H\"] for r in R), R"'
$PY -c "
import numpy as np; x = np.random.default_rng(3).standard_normal(1000); np.savetxt('$T/col.txt', np.c_[x, 2 * x + 1])"
"$TOOL" -q --samples "$T/col.txt" --estimators binning -o "$T/col.json" 2> "$T/err"; rc=$?
check "collinear 2-D: binning refuses (exit 1, says collinear)" '[ $rc -eq 1 ] && grep -q collinear "$T/err"'
# --ci: normal-t (default) is centred on H with half-width t_{R-1} se; quantile differs; a bad kind is a usage error
"$TOOL" -q --samples "$T/g.csv" --estimators knn --bootstrap 10 -o "$T/cin.json"
"$TOOL" -q --samples "$T/g.csv" --estimators knn --bootstrap 10 --ci quantile -o "$T/ciq.json"
check "--ci normal is centred on H, --ci quantile is not the same interval" '$PY -c "
import json
n = json.load(open(\"$T/cin.json\"))[\"results\"][0]; q = json.load(open(\"$T/ciq.json\"))[\"results\"][0]
lo, hi = n[\"H_ci\"]
assert abs((lo + hi) / 2 - n[\"H\"]) < 1e-12 and \"normal (t)\" in n[\"ci_method\"], n
assert q[\"H\"] == n[\"H\"] and q[\"H_ci\"] != n[\"H_ci\"] and \"normal\" not in q[\"ci_method\"], q"'
"$TOOL" -q --samples "$T/g.csv" --ci bogus -o "$T/cib.json" 2>/dev/null; rc=$?
check "--ci bogus: usage error exit 2, no file" '[ $rc -eq 2 ] && [ ! -e "$T/cib.json" ]'
check "--help exits 0" '"$TOOL" --help >/dev/null'
exit $fail
