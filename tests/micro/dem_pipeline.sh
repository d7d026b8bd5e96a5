#!/usr/bin/env bash
# End to end on real DEM output: gen-assembly (100 disks) -> biaxial-load (3 % forward, 4
# snapshots) -> topo-voids -> extract-micro -> draw-assembly. Checks invariants and identities
# on every frame. Usage: dem_pipeline.sh GEN BIAX TOPO_VOIDS EXTRACT_MICRO DRAW_ASSEMBLY
set -euo pipefail
GEN=$(realpath "$1") BIAX=$(realpath "$2") TV=$(realpath "$3") EM=$(realpath "$4") DA=$(realpath "$5")
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"
fails=0
values() { h5dump -d "$2" -y -w 0 -o vals "$1" >/dev/null && tr ',' '\n' <vals | tr -d ' ' | sed '/^$/d'; }
check() {  # check FILE DATASET AWK-CONDITION-ON-$1 DESCRIPTION
  local bad
  bad=$(values "$1" "$2" | awk "{ r++; if (!($3)) c++ } END { print (r ? c + 0 : -1) }")
  if [ "$bad" -eq 0 ]; then echo "ok   $4"; else echo "FAIL $4 ($bad rows)"; fails=$((fails + 1)); fi
}
"$GEN" -q -n 100 --seed 3 -o a.h5
"$BIAX" -q a.h5 -o t.h5 -I 1e-2 --eps-max 3 --no-reverse --snapshots-forward 0 1 2 3
"$TV" -q t.h5 -o v.h5
"$EM" -q t.h5 v.h5 -o m.h5
"$DA" -q t.h5 --voids v.h5 -o p.svg
check v.h5 /voids/invariants/ok '$1 == 1' "topology invariants hold on every frame"
check v.h5 /voids/invariants/tiled '$1 == 1' "faces tile the cell on every frame"
check m.h5 /micro/has_movements '$1 == 1' "movements recorded on every frame"
check m.h5 /micro/identities/particle_stress '$1 < 1e-12' "sum A_p sigma_p = A sigma"
check m.h5 /micro/identities/void_velocity_gradient '$1 < 1e-12' "sum A_v L_v = A L"
check m.h5 /micro/identities/spin_slip '$1 < 1e-12' "slip objective"
check m.h5 /micro/identities/spin_rolling '$1 < 1e-12' "rolling objective"
check m.h5 /micro/identities/recorded_stress '$1 < 1e-6' "contact stress = DEM's recorded stress"
check m.h5 /micro/voids/valence '$1 >= 3' "valences >= 3"
check m.h5 /micro/particles/coordination '$1 >= 2' "node coordination >= 2"
grep -q "</svg>" p.svg && echo "ok   picture" || { echo "FAIL picture"; fails=$((fails + 1)); }
echo "$fails failure(s)"
[ "$fails" -eq 0 ]
