#!/bin/bash
# entropy-estimate --piece K/N and --merge: the merge of all pieces is byte-identical (outside
# provenance) to the one-process run, JSON and CSV, whatever the order of the pieces and with an
# empty piece; pieces that do not fit together are refused (exit 1, `tool: file: what`), and a
# refused merge leaves an existing output as it was.
set -u
TOOL=$1
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
PY=/usr/bin/python3

# 3 synthetic specimens x 4 frames (forward phase), with a joint; seed S of the data
make_micro() {
  $PY - "$1" "$2" <<'PYEOF'
import sys, json, numpy as np, h5py
path, seed = sys.argv[1], int(sys.argv[2])
r = np.random.default_rng(seed)
with h5py.File(path, "w") as f:
    g = f.create_group("micro")
    g["phase"] = np.array([1, 1, 1, 1], dtype=np.int32)
    g["strain"] = np.array([[0.0, 0], [0.1, 0], [0.26, 0], [0.30, 0]])
    g["has_movements"] = np.ones(4, dtype=np.int32)
    n = 150
    g["particles/offset"] = np.arange(5, dtype=np.int64) * n
    g["particles/coordination"] = r.integers(3, 7, 4 * n).astype(np.int32)
    g["particles/velocity_x"] = r.standard_normal(4 * n)
    g["particles/velocity_y"] = r.standard_normal(4 * n) * 2
    g["contacts/offset"] = np.arange(5, dtype=np.int64) * n
    g["contacts/orientation"] = r.uniform(0, np.pi, 4 * n)
    g.attrs["joints"] = json.dumps({"particles/velocity": ["velocity_x", "velocity_y"]})
PYEOF
}
for s in 0 1 2; do make_micro "$T/micro-$s.h5" $((100 + s)); done
M="$T/micro-0.h5 $T/micro-1.h5 $T/micro-2.h5"
Q=particles/coordination,particles/velocity_x,contacts/orientation,particles/velocity
run() { "$TOOL" -q --study $M --quantities $Q --estimators plugin,kde,knn --bootstrap 4 "$@"; }
# everything but the provenance block (a top-level key: sorted, indented by one space)
body() { sed '/^ "provenance": \[/,/^ \],$/d' "$1"; }

run -o "$T/one.json" --csv "$T/one.csv"; rc=$?
for k in 1 2 3; do run --piece $k/3 -o "$T/p$k.json" || rc=1; done
check "one process and 3 pieces: exit 0" '[ $rc -eq 0 ]'
"$TOOL" -q --merge "$T/p3.json" "$T/p1.json" "$T/p2.json" -o "$T/m.json" --csv "$T/m.csv"
check "merge of 3 pieces (any order): JSON byte-identical outside provenance, CSV identical" \
  'cmp -s <(body "$T/one.json") <(body "$T/m.json") && cmp -s "$T/one.csv" "$T/m.csv"'
check "pieces by round robin: 1/3 has quantities 1 and 4, 2/3 quantity 2; the merge has no piece key" '$PY -c "
import json
p = [json.load(open(\"$T/p%d.json\" % k)) for k in (1, 2)]
assert p[0][\"piece\"][\"quantities\"] == [\"particles/coordination\", \"particles/velocity\"], p[0][\"piece\"]
assert p[1][\"piece\"][\"quantities\"] == [\"particles/velocity_x\"] and len(p[1][\"piece\"][\"selection\"]) == 4
assert {r[\"quantity\"] for r in p[1][\"results\"]} == {\"particles/velocity_x\"}
m = json.load(open(\"$T/m.json\")); assert \"piece\" not in m and m[\"provenance\"][-1][\"inputs\"][0][\"path\"].endswith(\"p3.json\")"'
rc=0
for k in 1 2 3 4 5; do run --piece $k/5 -o "$T/f$k.json" || rc=1; done
"$TOOL" -q --merge "$T"/f{1,2,3,4,5}.json -o "$T/m5.json" --csv "$T/m5.csv" || rc=1
check "5 pieces of 4 quantities (piece 5 empty): the merge is still the one-process output" \
  '[ $rc -eq 0 ] && $PY -c "import json; assert json.load(open(\"$T/f5.json\"))[\"results\"] == []" &&
   cmp -s <(body "$T/one.json") <(body "$T/m5.json") && cmp -s "$T/one.csv" "$T/m5.csv"'

# by quantity and by snapshot: 2 x 3 pieces (the 4 frames in blocks [0], [1], [2, 3])
rc=0
for k in 1 2; do for j in 1 2 3; do run --piece $k/2 --piece-snapshots $j/3 -o "$T/s$k.$j.json" || rc=1; done; done
"$TOOL" -q --merge "$T"/s2.3.json "$T"/s1.1.json "$T"/s2.1.json "$T"/s1.3.json "$T"/s1.2.json "$T"/s2.2.json \
  -o "$T/m23.json" --csv "$T/m23.csv" || rc=1
check "2 quantity pieces x 3 snapshot blocks (any order): the merge is the one-process output" \
  '[ $rc -eq 0 ] && $PY -c "
import json; s = json.load(open(\"$T/s1.3.json\"))[\"piece\"][\"snapshots\"]
assert s[\"frames\"] == [2, 3] and s[\"all\"] == [0, 1, 2, 3], s" &&
   cmp -s <(body "$T/one.json") <(body "$T/m23.json") && cmp -s "$T/one.csv" "$T/m23.csv"'

# refusals: exit 1, the offending file and what is wrong; an existing output is kept
refused() {  # refused "what" "message regex" pieces...
  local what=$1 msg=$2; shift 2
  echo keep > "$T/out.json"; echo keep > "$T/out.csv"
  "$TOOL" -q --merge "$@" -o "$T/out.json" --csv "$T/out.csv" 2> "$T/err"; local rc=$?
  check "refused: $what (exit 1, message, outputs untouched)" \
    '[ $rc -eq 1 ] && grep -Eq "^entropy-estimate: .*: $msg" "$T/err" && [ "$(cat "$T/out.json" "$T/out.csv")" = "$(printf "keep\nkeep")" ]' \
    || cat "$T/err"
}
refused "a piece missing" "piece 2 of 3 missing" "$T/p1.json" "$T/p3.json"
refused "a piece given twice" "piece 2/3 is given twice" "$T/p1.json" "$T/p2.json" "$T/p2.json" "$T/p3.json"
refused "pieces of different splits" "is piece 2/5, .* is one of 3" "$T/p1.json" "$T/f2.json" "$T/p3.json"
refused "a complete output" "not a piece" "$T/p1.json" "$T/one.json"
refused "a snapshot block missing" "piece 2.3 of 2x3 missing" "$T"/s1.{1,2,3}.json "$T"/s2.{1,2}.json
run --piece 2/2 -o "$T/q22.json"
refused "snapshot blocks of another split" "is piece 2/2, .* has 3 snapshot block" "$T/s1.1.json" "$T/q22.json"
run --piece 2/3 --seed 7 -o "$T/seed.json"
refused "another seed" "parameter 'seed' is 7, in .*p1.json 1" "$T/p1.json" "$T/seed.json" "$T/p3.json"
"$TOOL" -q --study $M --quantities particles/velocity_x,contacts/orientation,particles/coordination --estimators plugin,kde,knn \
  --bootstrap 4 --piece 2/3 -o "$T/sel.json"
refused "another selection" "(parameter 'quantities'|selects other quantities)" "$T/p1.json" "$T/sel.json" "$T/p3.json"
$PY - "$T/p2.json" "$T/ver.json" <<'PYEOF'
import sys, json
d = json.load(open(sys.argv[1])); d["provenance"][-1]["version"] = "0.0.0-other"
json.dump(d, open(sys.argv[2], "w"), indent=1)
PYEOF
refused "another toolkit version" "made by toolkit version 0.0.0-other" "$T/p1.json" "$T/ver.json" "$T/p3.json"
# the same path with other contents: a specimen regenerated between the pieces
cp "$T/micro-1.h5" "$T/micro-1.orig"; make_micro "$T/micro-1.h5" 555
run --piece 2/3 -o "$T/chg.json"
mv "$T/micro-1.orig" "$T/micro-1.h5"
refused "an input changed between the pieces (SHA-256)" "input .*micro-1.h5 has SHA-256 [0-9a-f]{64}, in .*p1.json [0-9a-f]{64}" \
  "$T/p1.json" "$T/chg.json" "$T/p3.json"
"$TOOL" -q --merge "$T"/p{1,2,3}.json --seed 3 -o "$T/x.json" 2> "$T/err"; rc=$?
check "--merge with a computing option: usage error exit 2, no output" \
  '[ $rc -eq 2 ] && grep -q "seed is not allowed" "$T/err" && [ ! -e "$T/x.json" ]'
"$TOOL" -q --samples "$T/one.csv" --piece 1/2 -o "$T/x.json" 2>/dev/null; rc1=$?
run --piece 3/2 -o "$T/x.json" 2>/dev/null; rc2=$?
check "--piece without --study, or K > N: usage error exit 2" '[ $rc1 -eq 2 ] && [ $rc2 -eq 2 ] && [ ! -e "$T/x.json" ]'
exit $fail
