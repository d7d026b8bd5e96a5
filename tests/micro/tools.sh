#!/usr/bin/env bash
# Shell tests of topo-voids and extract-micro on hand-made trajectories.
# Usage: tools.sh MAKE_TRAJECTORY TOPO_VOIDS EXTRACT_MICRO DRAW_ASSEMBLY
set -u
MK=$(realpath "$1") TV=$(realpath "$2") EM=$(realpath "$3") DA=$(realpath "$4")
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
export SOURCE_DATE_EPOCH=1700000000
fails=0
ok()   { echo "ok   $*"; }
bad()  { echo "FAIL $*"; fails=$((fails + 1)); }
expect_rc() {  # expect_rc RC DESCRIPTION cmd...
  local want=$1 what=$2; shift 2
  "$@" >"$W/out" 2>"$W/err"; local rc=$?
  if [ "$rc" -eq "$want" ]; then ok "$what (exit $rc)"; else bad "$what: exit $rc, wanted $want"; cat "$W/err"; fi
}
values() { h5dump -d "$2" -y -w 0 -o "$W/vals" "$1" >/dev/null && tr ',' '\n' <"$W/vals" | tr -d ' ' | sed '/^$/d'; }
all_equal() {  # all_equal FILE DATASET VALUE [FROM TO] (1-based rows)
  local n
  n=$(values "$1" "$2" | sed -n "${4:-1},${5:-\$}p" | awk -v v="$3" '{ r++; d = $1 - v; if (d < 0) d = -d; if (d > 1e-9) c++ } END { print (r ? c + 0 : -1) }')
  if [ "$n" -eq 0 ]; then ok "$2 == $3 (rows ${4:-1}..${5:-end})"; else bad "$2: $n rows differ from $3"; fi
}
# contact_rates FILE DATASET "V0 V60 V120" "V0 V60 V120": each row of the 72-link frames 0 and 1
# equals the hand value for its link direction theta = 0, 60, 120 degrees (from contacts/orientation).
contact_rates() {
  local n
  values "$1" /micro/contacts/orientation >"$W/theta"  # (values shares one scratch file: one at a time)
  n=$(values "$1" "$2" | paste -d' ' "$W/theta" - |
      awk -v f0="$3" -v f1="$4" 'BEGIN { split(f0, a, " "); split(f1, b, " ") }
        { r++; k = int($1 / (atan2(0, -1) / 3) + 0.5) % 3; want = (r <= 72 ? a[k + 1] : b[k + 1]);
          d = $2 - want; if (d < 0) d = -d; if (d > 1e-6) c++ }
        END { print (r == 144 ? c + 0 : -1) }')
  if [ "$n" -eq 0 ]; then ok "$2: hand values per link direction (both frames)"; else bad "$2: $n of 144 rows differ from the hand values"; fi
}
grep_err() { if grep -q "$1" "$W/err"; then ok "message mentions '$1'"; else bad "message lacks '$1':"; cat "$W/err"; fi; }

cd "$W"
for k in tri loose missing nan empty nomove; do "$MK" $k $k.h5 || bad "fixture $k"; done

expect_rc 0 "topo-voids --help" "$TV" --help
grep -q "Usage" out && ok "help text" || bad "help text"
expect_rc 0 "extract-micro --help" "$EM" --help
expect_rc 2 "topo-voids without -o is a usage error" "$TV" tri.h5

# Triangular packing (voids across the boundary): every valence 3, e_v known, invariants ok.
expect_rc 0 "topo-voids tri" "$TV" -q tri.h5 -o tri.voids.h5
all_equal tri.voids.h5 /voids/faces/valence 3
all_equal tri.voids.h5 /voids/faces/void_ratio "$(awk 'BEGIN { h = atan2(1, 0); print (sqrt(3) - h) / h }')"
all_equal tri.voids.h5 /voids/invariants/ok 1
all_equal tri.voids.h5 /voids/invariants/euler 0
all_equal tri.voids.h5 /voids/links/journal 3

# Same input -> same bytes.
cp tri.voids.h5 tri.voids.first.h5
expect_rc 0 "topo-voids rerun" "$TV" -q tri.h5 -o tri.voids.h5
cmp -s tri.voids.h5 tri.voids.first.h5 && ok "topo-voids output byte-identical on rerun" || bad "topo-voids rerun differs"

# Affine movements: every void rate is the imposed L (frame 0: L = [[-1, .2], [.1, .5]],
# frame 1: L = [[-1, 0], [0, 1]]); 48 voids per frame.
expect_rc 0 "extract-micro tri" "$EM" -q tri.h5 tri.voids.h5 -o tri.micro.h5
all_equal tri.micro.h5 /micro/voids/dilation -0.5 1 48
all_equal tri.micro.h5 /micro/voids/compression -1.5 1 48
all_equal tri.micro.h5 /micro/voids/shear 0.3 1 48
all_equal tri.micro.h5 /micro/voids/rotation 0.1 1 48
all_equal tri.micro.h5 /micro/voids/dilation 0 49 96
all_equal tri.micro.h5 /micro/voids/compression -2 49 96
all_equal tri.micro.h5 /micro/particles/velocity_x 0
all_equal tri.micro.h5 /micro/particles/coordination 6
all_equal tri.micro.h5 /micro/has_movements 1
# Contact rates of the affine field (19 of the 72 links per frame cross the boundary; d_mean = |l|
# = 1): normal n.L.n, slip = rigid rotation t.L.n, rolling 0. Frame 0 at theta = 0, 60, 120 deg:
# n.L.n = -1, -1/4 + 0.3 sqrt(3)/4 + 3/8, -1/4 - 0.3 sqrt(3)/4 + 3/8; t.L.n = 0.1,
# 1.5 sqrt(3)/4 - 1/8, -1.5 sqrt(3)/4 - 1/8. Frame 1: n.L.n = -cos 2theta, t.L.n = sin 2theta.
contact_rates tri.micro.h5 /micro/contacts/normal_rate "-1 0.2549038 -0.0049038" "-1 0.5 0.5"
contact_rates tri.micro.h5 /micro/contacts/slip_rate "0.1 0.5245191 -0.7745191" "0 0.8660254 -0.8660254"
contact_rates tri.micro.h5 /micro/contacts/rigid_rotation_rate "0.1 0.5245191 -0.7745191" "0 0.8660254 -0.8660254"
contact_rates tri.micro.h5 /micro/contacts/rolling_rate "0 0 0" "0 0 0"
h5dump -a /micro/voids/dilation/unit tri.micro.h5 >/dev/null 2>&1 && ok "unit attribute present" || bad "unit attribute"
h5dump -a /micro/contacts/normal_force/normalisation tri.micro.h5 | grep -q "p d_mean" && ok "normalisation attribute" || bad "normalisation attribute"
h5dump -a /micro/joints tri.micro.h5 | grep -q "particles/velocity" && ok "joints attribute" || bad "joints attribute"
cp tri.micro.h5 tri.micro.first.h5
expect_rc 0 "extract-micro rerun" "$EM" -q tri.h5 tri.voids.h5 -o tri.micro.h5
cmp -s tri.micro.h5 tri.micro.first.h5 && ok "extract-micro output byte-identical on rerun" || bad "extract-micro rerun differs"

# A very loose graph whose faces wrap the torus: flagged, excluded, counted; not an error.
expect_rc 0 "topo-voids loose" "$TV" -q loose.h5 -o loose.voids.h5
all_equal loose.voids.h5 /voids/invariants/n_wrapping 2
all_equal loose.voids.h5 /voids/invariants/n_voids 0
all_equal loose.voids.h5 /voids/invariants/ok 1
expect_rc 0 "extract-micro loose" "$EM" -q loose.h5 loose.voids.h5 -o loose.micro.h5

# Bad input: clear error, exit 1, no output file.
expect_rc 1 "contact naming a missing particle" "$TV" -q missing.h5 -o m.voids.h5
grep_err "missing particle"
[ ! -e m.voids.h5 ] && ok "no half file" || bad "output left behind"
expect_rc 1 "NaN force" "$TV" -q nan.h5 -o n.voids.h5
grep_err "non-finite force"
expect_rc 1 "empty contact list" "$TV" -q empty.h5 -o e.voids.h5
grep_err "empty contact list"
[ ! -e e.voids.h5 ] && ok "no half file" || bad "output left behind"
"$TV" -q nomove.h5 -o nomove.voids.h5 || bad "topo-voids nomove"
expect_rc 1 "snapshot without movements (default: error)" "$EM" -q nomove.h5 nomove.voids.h5 -o nm.h5
grep_err "no movements"
[ ! -e nm.h5 ] && ok "no half file" || bad "output left behind"
expect_rc 0 "snapshot without movements, --movements skip" "$EM" -q --movements skip nomove.h5 nomove.voids.h5 -o nm.h5
all_equal nm.h5 /micro/has_movements 0
values nm.h5 /micro/voids/dilation | head -1 | grep -qi nan && ok "skipped movements are NaN (flagged)" || bad "skip not NaN"
expect_rc 1 "voids file of another trajectory" "$EM" -q tri.h5 loose.voids.h5 -o x.h5
expect_rc 1 "voids file that is not a voids file" "$EM" -q tri.h5 tri.h5 -o x.h5
expect_rc 2 "bad --movements value" "$EM" --movements maybe tri.h5 tri.voids.h5 -o x.h5

# draw-assembly: SVG with voids of the matching frame; PNG when a converter is installed.
expect_rc 0 "draw-assembly --help" "$DA" --help
expect_rc 0 "draw-assembly tri frame 1 with voids" "$DA" -q tri.h5 --frame 1 --voids tri.voids.h5 -o tri.svg
grep -q "</svg>" tri.svg && ok "complete SVG" || bad "SVG incomplete"
grep -q 'id="voids"' tri.svg && ok "void layer" || bad "void layer missing"
grep -q 'id="force_chains"' tri.svg && ok "force chain layer" || bad "force chain layer missing"
expect_rc 1 "draw-assembly with the voids file of another trajectory" "$DA" -q tri.h5 --voids loose.voids.h5 -o x.svg
[ ! -e x.svg ] && ok "no half file" || bad "output left behind"
# a converter on PATH may not convert SVG (a stand-in, a build without the SVG delegate): probe it
# the way draw-assembly calls it, then expect a PNG, or else a clear error and no half file
printf '<svg xmlns="http://www.w3.org/2000/svg" width="4" height="4"><rect width="4" height="4"/></svg>' > probe.svg
if { command -v rsvg-convert >/dev/null && rsvg-convert -o probe.png probe.svg; } 2>/dev/null ||
   { ! command -v rsvg-convert >/dev/null && command -v convert >/dev/null && convert probe.svg png:probe.png; } 2>/dev/null &&
   head -c 8 probe.png 2>/dev/null | grep -q PNG; then
  expect_rc 0 "draw-assembly --png" "$DA" -q tri.h5 -o tri2.svg --png tri2.png
  [ -s tri2.png ] && head -c 8 tri2.png | grep -q PNG && ok "PNG written" || bad "PNG missing"
elif command -v rsvg-convert >/dev/null || command -v convert >/dev/null; then
  expect_rc 1 "draw-assembly --png with a converter that cannot convert SVG" "$DA" -q tri.h5 -o tri3.svg --png tri3.png
  [ ! -e tri3.png ] && [ ! -e tri3.png.tmp ] && ok "no half PNG" || bad "half PNG left behind"
else
  echo "skip PNG (no rsvg-convert or convert)"
fi

echo "$fails failure(s)"
[ "$fails" -eq 0 ]
