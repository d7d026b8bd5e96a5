#!/usr/bin/env bash
# Figures of a study run (study.md section 7) from the tables written by study-report and
# entropy-estimate: PNG and SVG with gnuplot. Usage: scripts/figures.sh OUT_DIR
set -euo pipefail
out=${1:?usage: figures.sh OUT_DIR}
tab=$out/tables; fig=$out/figures; tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mkdir -p "$fig"
command -v gnuplot >/dev/null || { echo "figures.sh: gnuplot not found (apt-get install gnuplot-nox)" >&2; exit 1; }

# split a CSV (header after '#' comments) into one file per value of the key columns
split_csv() {  # file keycols... -> $tmp/<prefix>_<k1>_<k2>.dat
  local f=$1 prefix=$2; shift 2
  awk -F, -v pre="$tmp/$prefix" -v keys="$*" '
    BEGIN { nk = split(keys, K, " ") }
    /^#/ || NF == 0 { next }
    !hdr { hdr = 1; next }
    { name = pre; for (i = 1; i <= nk; i++) name = name "_" $K[i]; gsub(/[^A-Za-z0-9_.\/-]/, "_", name); print > (name ".dat") }' "$f"
}

plot() {  # name gnuplot-body: writes fig/name.png and fig/name.svg
  local name=$1 body=$2
  for term in png svg; do
    if [ $term = png ]; then t="set terminal pngcairo size 1200,900 font 'Sans,11'"; else t="set terminal svg size 1200,900 font 'Sans,11' dynamic"; fi
    gnuplot <<GP
$t
set output '$fig/$name.$term'
set datafile separator ','
set grid
$body
GP
  done
}

# ---- bulk means: q/p, e, fabric anisotropy, coordination vs eps11 (dense/loose, both phases)
if [ -s "$tab/series_mean.csv" ]; then
  split_csv "$tab/series_mean.csv" mean 1 2
  lines() {  # column
    local c=$1 s=""
    for d in dense loose; do for p in 1 2; do
      f=$tmp/mean_${d}_${p}.dat; [ -s "$f" ] || continue
      col=$([ $d = dense ] && echo "#1f77b4" || echo "#d62728"); dt=$([ $p = 1 ] && echo 1 || echo 2)
      ph=$([ $p = 1 ] && echo forward || echo reversal)
      s="$s${s:+, }'$f' using 3:$c with lines lw 2 lc rgb '$col' dt $dt title '$d $ph'"
    done; done; echo "$s"
  }
  plot bulk_means "
set multiplot layout 2,2 title 'Mean of all specimens (forward solid, reversal dashed)'
set xlabel 'eps11 (%)'
set ylabel 'q/p'; plot $(lines 5)
set ylabel 'void ratio e'; plot $(lines 7)
set ylabel 'fabric anisotropy F11 - F22'; plot $(lines 9)
set ylabel 'coordination 2M/N'; plot $(lines 11)
unset multiplot"
fi

# ---- q/p of every specimen (scatter)
if [ -s "$tab/qp_all.csv" ]; then
  split_csv "$tab/qp_all.csv" qp 1
  s=""
  [ -s "$tmp/qp_dense.dat" ] && s="'$tmp/qp_dense.dat' using 4:5 with points pt 7 ps 0.3 lc rgb '#1f77b4' title 'dense'"
  [ -s "$tmp/qp_loose.dat" ] && s="$s${s:+, }'$tmp/qp_loose.dat' using 4:5 with points pt 7 ps 0.3 lc rgb '#d62728' title 'loose'"
  [ -n "$s" ] && plot qp_all "set xlabel 'eps11 (%)'; set ylabel 'q/p'; set title 'q/p of every specimen'; plot $s"
fi

# ---- densities of a quantity at several strains (one panel per density)
for q in particles_stress_pressure voids_rotation; do
  f=$tab/density_$q.csv; [ -s "$f" ] || continue
  split_csv "$f" dens_$q 1 3
  body="set multiplot layout 1,2 title 'density of $q at several eps11 (forward)'
set xlabel '$q'; set ylabel 'probability density'"
  for d in dense loose; do
    s=""
    for g in "$tmp"/dens_${q}_${d}_*.dat; do
      [ -s "$g" ] || continue
      e=${g##*_${d}_}; e=${e%.dat}
      s="$s${s:+, }'$g' using 4:5 with lines lw 2 title 'eps11 = $e %'"
    done
    [ -n "$s" ] && body="$body
set title '$d'; plot $s"
  done
  name=$([ $q = particles_stress_pressure ] && echo density_particle_pressure || echo density_void_rotation)
  plot "$name" "$body
unset multiplot"
done

# ---- entropy figures (from entropy-estimate's tidy CSV), if present
if [ -x "$(dirname "$0")/figures-entropy.sh" ]; then
  bash "$(dirname "$0")/figures-entropy.sh" "$out" "$tmp"
fi
echo "figures.sh: figures in $fig/" >&2
