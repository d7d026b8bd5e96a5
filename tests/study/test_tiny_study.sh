#!/usr/bin/env bash
# make study SCALE=tiny end to end on the tools just built; checks that every output is there,
# JSON schemas and numbers are sane, the voids/micro invariants held (the tools fail otherwise),
# and that a second make does nothing.
set -euo pipefail
src=$1 build=$2
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mk() { make -C "$src" --no-print-directory SCALE=tiny BUILD="$build" OUT="$out" ${STUDY_TEST_ARGS:-} -o build -o deps "$@"; }
start=$(date +%s)
mk study >"$out.log" 2>&1 || { tail -40 "$out.log"; fail "make study SCALE=tiny failed"; }
echo "tiny study: $(( $(date +%s) - start )) s"
for d in dense loose; do
  for k in 001 002; do
    for f in assembly traj voids micro; do [ -s "$out/$d/$f-$k.h5" ] || fail "missing $d/$f-$k.h5"; done
    [ -s "$out/$d/traj-$k.h5.xdmf" ] || fail "missing XDMF sidecar of $d/traj-$k.h5"
    h5ls "$out/$d/traj-$k.h5/h5md/modules" | grep -q granular || fail "$d/traj-$k.h5 lacks the granular module"
  done
  [ -s "$out/$d/entropy.json" ] && [ -s "$out/$d/entropy.csv" ] || fail "missing $d entropy outputs"
done
for f in stationarity.json report.md figures/bulk_means.png figures/qp_all.png figures/hcs_grid.png \
         figures/hcs_particle_deviator.png figures/hu_particle_velocity.png figures/assembly_dense.svg \
         figures/density_particle_pressure.png figures/density_void_rotation.png; do
  [ -s "$out/$f" ] || fail "missing $f"
done
python3 "$(dirname "$0")/check_tables.py" "$out/tables" qp_all.csv series_mean.csv entropy.csv \
  density_particles_stress_pressure.csv density_voids_rotation.csv || fail "study tables do not load as numbers"
python3 - "$out" <<'PY'
import json, math, sys
out = sys.argv[1]
def finite(x, where):
    if isinstance(x, float) and not math.isfinite(x): raise SystemExit(f"FAIL: non-finite number in {where}")
    if isinstance(x, dict): [finite(v, where) for v in x.values()]
    if isinstance(x, list): [finite(v, where) for v in x]
st = json.load(open(f"{out}/stationarity.json"))
assert st["schema"] == "stationarity-test/2", st["schema"]
finite(st, "stationarity.json")
for d in ("dense", "loose"):
    assert d in st["results"], d
    assert len(st["results"][d]["stationarity"]["intervals"]) == 2
    e = json.load(open(f"{out}/{d}/entropy.json"))
    assert e["schema"].startswith("entropy-estimate/"), e["schema"]
    finite(e, f"{d}/entropy.json")
    rows = e["results"]
    qs = {r["quantity"] for r in rows}
    assert len(qs) >= 20, f"{d}: only {len(qs)} quantities"
    ok = [r for r in rows if r.get("H") is not None]
    assert len(ok) > 0.5 * len(rows), f"{d}: most estimates failed"
    # every null carries a reason
    for r in rows:
        if r.get("H") is None: assert r.get("flags") or r.get("error"), r
    assert len(e["provenance"]) >= 4, "provenance chain too short"
c = st["results"]["convergence"]["forward"]["void_ratio"]
assert c["dense"]["mean"] < c["loose"]["mean"] + 0.05, c
print("tiny study outputs: schemas valid, numbers finite")
PY
# nothing left to do on a second run
redo=$(mk -n study | grep -e "/bin/" || true)
[ -z "$redo" ] || fail "a second make would redo work: $redo"
# one more specimen per density must re-pool both densities' entropies (a blanket .SECONDARY once
# let make skip them: the new micro files were "secondary", so entropy.json looked up to date)
# (each density's entropy is ENTROPY_PIECES pieces, 26 by default, and their merge)
plan=$(mk -n study SPECIMENS=3)
more=$(grep -c -e "entropy-estimate -q --merge" <<< "$plan" || true)
pieces=$(grep -c -e "entropy-estimate -q --study" <<< "$plan" || true)
[ "$more" = 2 ] && [ "$pieces" = 52 ] ||
  fail "SPECIMENS=3 on a 2-specimen OUT plans $more entropy re-poolings (merges) of $pieces pieces, not 2 of 52"
echo "tiny study: all checks passed"
