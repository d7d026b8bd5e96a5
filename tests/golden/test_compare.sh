#!/usr/bin/env bash
# compare.sh and canon.py's digest must see every change of content and nothing else: on a tree
# made of the fixture's trajectories plus a JSON and a CSV, each case alters one thing in a
# copy and states whether compare.sh must fail (naming the file) and whether the file's digest
# must move. Needs python3-h5py (deps.sh test) to edit the HDF5 copies.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3; [ -x "$py" ] || py=python3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

base=$work/base
mkdir -p "$base/dense" "$base/tables"
cp "$here/fixture/dense/traj-001.h5" "$base/dense/"
cat > "$base/result.json" <<EOF
{"schema": "x/1", "provenance": [{"tool": "x", "start": "2026-01-01T00:00:00Z", "host": "a"}],
 "parameters": {"input": "dense/traj-001.h5", "n": 3},
 "results": {"H": 0.1, "rows": [{"q": "p", "H": 1.25, "flags": null}]}}
EOF
printf 'quantity,H\np,1.25\nq,0.5\n' > "$base/tables/t.csv"

# CASE NAME EXPECT(differ|same) FILE DIGEST(moves|stays) -- a python snippet editing the copy
# (h5py as h5, np as numpy, json; `f` is the path of FILE inside the copy)
case_() {
  local name=$1 expect=$2 file=$3 digest=$4 code=$5 copy=$work/$1 out rc d0 d1
  cp -r "$base" "$copy"
  "$py" - "$copy/$file" <<PY || fail "$name: the edit failed"
import sys, json, os, h5py, numpy as np
f = sys.argv[1]
$code
PY
  set +e; out=$(bash "$here/compare.sh" --old-root "$base" --new-root "$base" "$base" "$copy" 2>&1); rc=$?; set -e
  if [ "$expect" = differ ]; then
    [ $rc -eq 1 ] || fail "$name: compare.sh exit $rc, expected 1 (a difference)"$'\n'"$out"
    echo "$out" | grep -q "^| $file | DIFFERS\|^| $file | missing" || fail "$name: $file not reported"$'\n'"$out"
    [ "$(echo "$out" | grep -c 'DIFFERS\|missing in')" -eq 1 ] || fail "$name: other files reported"$'\n'"$out"
  else
    [ $rc -eq 0 ] || fail "$name: compare.sh exit $rc, expected 0"$'\n'"$out"
  fi
  if [ -f "$copy/$file" ]; then
    d0=$("$py" "$here/canon.py" digest "$base" "$file") d1=$("$py" "$here/canon.py" digest "$copy" "$file")
    if [ "$digest" = moves ]; then [ "$d0" != "$d1" ] || fail "$name: the digest of $file did not move"
    else [ "$d0" = "$d1" ] || fail "$name: the digest of $file moved: $(diff <(echo "$d0") <(echo "$d1") | head -3)"; fi
  fi
  echo "ok: $name ($expect$([ $rc -eq 1 ] && echo ": $(echo "$out" | grep -m1 'DIFFERS\|missing in' | cut -d'|' -f4 | cut -c1-70)"))"
  rm -rf "$copy"
}

t=dense/traj-001.h5
case_ untouched same $t stays 'pass'
case_ position_one_ulp differ $t moves '
with h5py.File(f, "r+") as h:
    d = h["particles/all/position/value"]; v = d[0, 7, 1]; d[0, 7, 1] = np.nextafter(v, np.inf)'
case_ contact_force_last differ $t moves '
with h5py.File(f, "r+") as h:
    d = h["contacts/normal_force"]; d[-1] = d[-1] * (1 + 1e-12)'
case_ unit_attribute differ $t moves '
with h5py.File(f, "r+") as h:
    a = h["particles/all/position/value"].attrs; assert "unit" in a; a["unit"] = "d_l"'
case_ attribute_added_to_group differ $t moves '
with h5py.File(f, "r+") as h: h["particles/all/position"].attrs["note"] = "x"'
case_ parameter_value differ $t moves '
with h5py.File(f, "r+") as h:
    s = h["parameters/biaxial-load"][()].decode(); del h["parameters/biaxial-load"]
    assert "\"mu\":0.5" in s
    h["parameters/biaxial-load"] = np.bytes_(s.replace("\"mu\":0.5", "\"mu\":0.50000001"))'
case_ extra_dataset differ $t moves '
with h5py.File(f, "r+") as h: h["observables/extra"] = np.zeros(3)'
case_ dataset_removed differ $t moves '
with h5py.File(f, "r+") as h: del h["observables/void_ratio"]'
case_ creator_name differ $t moves '
with h5py.File(f, "r+") as h: h["h5md/creator"].attrs["name"] = np.bytes_("other-tool")'
case_ provenance_rewritten same $t stays '
with h5py.File(f, "r+") as h:
    del h["provenance"]; h["provenance"] = np.bytes_("[{\"tool\": \"x\", \"host\": \"elsewhere\"}]")'
case_ creator_version same $t stays '
with h5py.File(f, "r+") as h: h["h5md/creator"].attrs["version"] = np.bytes_("v9.9-1-gabcdef0")'
case_ json_number_one_ulp differ result.json moves '
d = json.load(open(f)); d["results"]["rows"][0]["H"] = float(np.nextafter(1.25, 2)); json.dump(d, open(f, "w"))'
case_ json_int_becomes_float differ result.json moves '
d = json.load(open(f)); d["parameters"]["n"] = 3.0; json.dump(d, open(f, "w"))'
case_ json_key_added differ result.json moves '
d = json.load(open(f)); d["results"]["rows"][0]["extra"] = None; json.dump(d, open(f, "w"))'
case_ json_provenance_only same result.json stays '
d = json.load(open(f)); d["provenance"][0]["host"] = "b"; d["provenance"].append({}); json.dump(d, open(f, "w"))'
case_ json_reformatted same result.json stays '
d = json.load(open(f)); json.dump(d, open(f, "w"), indent=2, sort_keys=True)'
case_ csv_digit differ tables/t.csv moves '
open(f, "w").write("quantity,H\np,1.25\nq,0.6\n")'
case_ csv_line_added differ tables/t.csv moves '
open(f, "a").write("r,0.1\n")'
case_ file_removed differ tables/t.csv stays 'os.remove(f)'

# a tree written in another folder: its paths inside differ, the content does not
sed -i "s|\"dense/traj-001.h5\"|\"$base/dense/traj-001.h5\"|" "$base/result.json"
moved=$work/moved; cp -r "$base" "$moved"
sed -i "s|$base|$moved|g" "$moved/result.json"
grep -q "$moved/dense" "$moved/result.json" || fail "the moved tree's JSON does not name its folder"
bash "$here/compare.sh" "$base" "$moved" > /dev/null || fail "a moved tree (paths replaced) reported as different"
sed -i 's|"n": 3|"n": 4|' "$moved/result.json"
! bash "$here/compare.sh" "$base" "$moved" > /dev/null || fail "a moved tree with a changed value passed"
echo "ok: moved tree (same; then one value changed: differs)"
echo "compare.sh and canon.py: all cases pass"
