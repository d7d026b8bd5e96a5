#!/usr/bin/env bash
# make finite-size (issue 18) end to end at the tiny scale on the tools just built: two sizes,
# each a study of its own up to stationarity.json, then finite_size.py's table and JSON; checks
# that every size is there with finite numbers in range, the cost per particle-step is measured
# and the KL rows carry their noise floor.
set -euo pipefail
src=$1 build=$2
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
make -C "$src" --no-print-directory SCALE=tiny BUILD="$build" OUT="$out" FS_SIZES="200:2 300:2" \
  -o build -o deps finite-size >"$out.log" 2>&1 || { tail -30 "$out.log"; fail "make finite-size failed"; }
for f in finite_size.json finite_size.md; do [ -s "$out/finite-size/$f" ] || fail "missing $f"; done
/usr/bin/python3 - "$out/finite-size/finite_size.json" <<'PY'
import json, math, sys
r = json.load(open(sys.argv[1]))
sizes = r["sizes"]
assert [s["N"] for s in sizes] == [200, 300], [s["N"] for s in sizes]
for s in sizes:
    assert s["ns_per_particle_step"] > 0 and math.isfinite(s["ns_per_particle_step"]), s
    assert s["core_s"].get("biaxial-load", 0) > 0, s["core_s"]
    for d in ("dense", "loose"):
        v = s["densities"][d]
        assert v["particles_pooled"] == 2 * s["N"], v
        assert 0 < v["rattler_fraction"][0] < 1, v
        assert 2 < v["coordination_rattler_free"][0] < 6, v
        assert 0.1 < v["void_ratio"][0] < 0.5, v
        assert v["q_over_p"][1] is not None and v["q_over_p"][1] >= 0, v  # a CI with 2 specimens
    assert s["hcs_zero_forward"], "no H^cs reaches-zero rows"
kl = r["kl_against_smallest"]
assert len(kl) == 2 * 5, len(kl)  # two densities x five quantities, N = 300 against N = 200
for k in kl:
    assert k["N"] == 300 and k["against_N"] == 200 and k["kl"] >= 0 and k["null_p95"] is not None, k
print("finite size: 2 sizes, numbers in range, cost and KL noise floors present")
PY
echo "finite size: all checks passed"
