#!/usr/bin/env bash
# Benchmark: time per snapshot of topology + micro quantities for 676 and 10816 disks, as a
# ratio to the DEM time that produced the snapshot (study.md section 2 defaults).
# Usage: tests/bench/micro_bench.sh [BUILD_DIR]   (default: build; builds the needed targets)
#
# Input: a 676-disk dense assembly made by gen-assembly (seed 1), tiled 4 x 4 for 10816 disks
# (contacts of the tiled copy from overlaps, f_n = kn delta); synthetic movements (the timing
# does not depend on them). Without gen-assembly: the LAMMPS-prepared peer assembly
# (../shared/peers/lammps/assembly_dense_mu0.2.data), else the synthetic jammed packing.
#
# DEM time per snapshot, both measured IN THIS RUN on the same assemblies:
#  - ours: biaxial-load over eps11 = 0 -> 0.2 % (I = 1e-3, defaults), wall time scaled to one
#    snapshot of the default protocol: 59 % strain over 43 snapshots -> x (0.59/43)/0.002
#    (start-up and file writing included, so this slightly overstates the DEM time);
#  - LAMMPS peer (in.bench, same contact law, kn = 1e4, dt = 1e-3, I = 1e-3): timesteps/s, one
#    snapshot = 0.59/43/(I dt) + 1e-4/(I dt) = 13820 steps.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
BUILD=${1:-$root/build}
peer=$root/../shared/peers/lammps
[ -d "$peer" ] || peer=/work/shared/peers/lammps
bin=$BUILD/bin
cmake --build "$BUILD" --target micro_bench topo-voids extract-micro -j2 >/dev/null
have_dem=0
cmake --build "$BUILD" --target gen-assembly biaxial-load -j2 >/dev/null 2>&1 && have_dem=1
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
export SOURCE_DATE_EPOCH=1700000000
now() { date +%s.%N; }

if [ $have_dem = 1 ]; then
  t0=$(now); "$bin/gen-assembly" -q -n 676 --seed 1 -o "$W/a676.h5"; t1=$(now)
  src=(--h5 "$W/a676.h5"); what="gen-assembly dense, 676 disks, seed 1 ($(awk -v a=$t0 -v b=$t1 'BEGIN{printf "%.0f", b-a}') s to make)"
elif [ -r "$peer/assembly_dense_mu0.2.data" ]; then src=(--data "$peer/assembly_dense_mu0.2.data"); what="peer assembly (LAMMPS, dense mu_c=0.2)"
else src=(--synthetic); what="synthetic jammed packing"; fi
lmp_steps=$(awk 'BEGIN { I = 1e-3; dt = 1e-3; printf "%d", 0.59 / 43 / (I * dt) + 1e-4 / (I * dt) }')

echo "micro_bench: input $what; $(nproc) cores; $(date -u +%FT%TZ)"
fmt="%-6s %-6s %-6s %-8s %-8s %-8s %-6s %-6s %-8s %-8s %-9s %-8s %-9s\n"
printf "$fmt" N nodes links topo_ms micro_ms sum_ms Z\' e tools_ms dem_s ratio lmp_s lmp_ratio
for k in 1 4; do
  line=$("$bin/micro_bench" "${src[@]}" --tile $k --reps 7 --out "$W/b$k")
  read -r n tms mms nodes links voids rf z e <<<"$line"
  sum=$(awk -v a="$tms" -v b="$mms" 'BEGIN { printf "%.3f", a + b }')
  t0=$(now)
  "$bin/topo-voids" -q "$W/b$k.h5" -o "$W/b$k.voids.h5"
  "$bin/extract-micro" -q "$W/b$k.h5" "$W/b$k.voids.h5" -o "$W/b$k.micro.h5"
  t1=$(now)
  tools_ms=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.0f", (b - a) * 1000 }')
  dem=NA ratio=NA lmp=NA lratio=NA
  if [ $have_dem = 1 ]; then
    t0=$(now)
    "$bin/biaxial-load" -q "$W/b$k.h5" -o "$W/t$k.h5" --eps-max 0.2 --no-reverse --snapshots-forward 0 0.2
    t1=$(now)
    dem=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", (b - a) * (0.59 / 43) / 0.002 }')
    ratio=$(awk -v s="$sum" -v d="$dem" 'BEGIN { printf "%.1e", s / 1000 / d }')
  fi
  if command -v lmp >/dev/null; then
    nsteps=$(( k == 1 ? 4000 : 500 ))
    tps=$(cd "$W" && lmp -in "$peer/in.bench" -var data "$W/b$k.data" -var nsteps $nsteps -log none 2>/dev/null \
          | awk '/^Performance:/ { for (i = 1; i <= NF; i++) if ($(i) == "timesteps/s") print $(i-1) }' | tail -1)
    if [ -n "$tps" ]; then
      lmp=$(awk -v s="$lmp_steps" -v t="$tps" 'BEGIN { printf "%.2f", s / t }')
      lratio=$(awk -v s="$sum" -v d="$lmp" 'BEGIN { printf "%.1e", s / 1000 / d }')
    fi
  fi
  printf "$fmt" "$n" "$nodes" "$links" "$tms" "$mms" "$sum" "$z" "$e" "$tools_ms" "$dem" "$ratio" "$lmp" "$lratio"
done
echo "topo_ms, micro_ms: in-process median of 7 runs of build_topology and extract_micro on one snapshot;"
echo "tools_ms: topo-voids + extract-micro wall time on a 1-frame file (HDF5 I/O and start-up included);"
echo "dem_s: biaxial-load wall time per default snapshot (see header); lmp_s: LAMMPS peer, $lmp_steps steps;"
echo "ratio = sum_ms / dem_s, lmp_ratio = sum_ms / lmp_s."
