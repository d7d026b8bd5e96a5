#!/usr/bin/env bash
# Benchmark: time per snapshot of topology + micro quantities for 676 and 10816 disks, and its
# ratio to the DEM time that produced the snapshot (study.md section 2 defaults).
# Usage: tests/bench/micro_bench.sh [BUILD_DIR]   (default: build; builds the needed targets)
#
# Input: the LAMMPS-prepared peer assembly (../shared/peers/lammps/assembly_dense_mu0.2.data,
# 676 disks, a real jammed packing written by another program), tiled 4 x 4 for 10816 disks;
# contacts from overlaps, f_n = kn delta, synthetic movements (timing does not depend on them).
# Falls back to the synthetic jammed packing (tests/micro/jammed.hpp) if the peer file is absent.
#
# DEM time per snapshot: until biaxial-load lands, the LAMMPS peer (in.bench, same assembly,
# same contact law, kn = 1e4, dt = 1e-3, I = 1e-3) measured IN THIS RUN gives timesteps/s; the
# default protocol covers 59 % strain over 43 snapshots at d(eps)/dt = I, so one snapshot costs
# 0.59/43/(I dt) = 13721 steps, plus 100 steps for the movement increment d_eps = 1e-4.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
BUILD=${1:-$root/build}
peer=$root/../shared/peers/lammps
[ -d "$peer" ] || peer=/work/shared/peers/lammps
cmake --build "$BUILD" --target micro_bench topo-voids extract-micro -j2 >/dev/null
bin=$BUILD/bin
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
export SOURCE_DATE_EPOCH=1700000000

if [ -r "$peer/assembly_dense_mu0.2.data" ]; then src=(--data "$peer/assembly_dense_mu0.2.data"); what="peer assembly (LAMMPS, dense mu_c=0.2)"
else src=(--synthetic); what="synthetic jammed packing"; fi
steps_per_snapshot=$(awk 'BEGIN { I = 1e-3; dt = 1e-3; printf "%d", 0.59 / 43 / (I * dt) + 1e-4 / (I * dt) }')

now() { date +%s.%N; }
echo "micro_bench: input $what; $(nproc) cores; $(date -u +%FT%TZ)"
printf "%-7s %-8s %-8s %-9s %-9s %-9s %-7s %-7s %-10s %-10s %-9s %-9s\n" \
  N nodes links topo_ms micro_ms sum_ms Z\' e tools_ms lmp_tps dem_s ratio
for k in 1 4; do
  line=$("$bin/micro_bench" "${src[@]}" --tile $k --reps 7 --out "$W/b$k")
  read -r n tms mms nodes links voids rf z e <<<"$line"
  t0=$(now)
  "$bin/topo-voids" -q "$W/b$k.h5" -o "$W/b$k.voids.h5"
  "$bin/extract-micro" -q "$W/b$k.h5" "$W/b$k.voids.h5" -o "$W/b$k.micro.h5"
  t1=$(now)
  tools_ms=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", (b - a) * 1000 }')
  tps=NA dem=NA ratio=NA
  if command -v lmp >/dev/null; then
    nsteps=$(( k == 1 ? 4000 : 500 ))
    tps=$(cd "$W" && lmp -in "$peer/in.bench" -var data "$W/b$k.data" -var nsteps $nsteps -log none 2>/dev/null \
          | awk '/^Performance:/ { for (i = 1; i <= NF; i++) if ($(i) == "timesteps/s") print $(i-1) }' | tail -1)
    if [ -n "$tps" ]; then
      dem=$(awk -v s="$steps_per_snapshot" -v t="$tps" 'BEGIN { printf "%.2f", s / t }')
      ratio=$(awk -v a="$tms" -v b="$mms" -v d="$dem" 'BEGIN { printf "%.2e", (a + b) / 1000 / d }')
    else tps=NA; fi
  fi
  printf "%-7s %-8s %-8s %-9s %-9s %-9s %-7s %-7s %-10s %-10s %-9s %-9s\n" "$n" "$nodes" "$links" "$tms" "$mms" \
    "$(awk -v a="$tms" -v b="$mms" 'BEGIN { printf "%.3f", a + b }')" "$z" "$e" "$tools_ms" "$tps" "$dem" "$ratio"
done
echo "topo_ms, micro_ms: in-process median of 7 (build_topology, extract_micro); tools_ms: topo-voids +"
echo "extract-micro wall time incl. HDF5 I/O and start-up; dem_s = $steps_per_snapshot steps / lmp_tps (LAMMPS"
echo "peer, same assembly, this run); ratio = (topo + micro) / dem_s."
