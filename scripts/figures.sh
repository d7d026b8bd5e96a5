#!/usr/bin/env bash
# Figures of a study run (study.md section 7) from the tables written by study-report and
# entropy-estimate: PNG and SVG with gnuplot. Usage: scripts/figures.sh OUT_DIR
set -euo pipefail
out=${1:?usage: figures.sh OUT_DIR}
tab=$out/tables; fig=$out/figures; tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mkdir -p "$fig"
command -v gnuplot >/dev/null || { echo "figures.sh: gnuplot not found (apt-get install gnuplot-nox)" >&2; exit 1; }

# split a tidy CSV (one header row, see tables/README.md) into one file per value of the key columns
split_csv() {  # file keycols... -> $tmp/<prefix>_<k1>_<k2>.dat
  local f=$1 prefix=$2; shift 2
  awk -F, -v pre="$tmp/$prefix" -v keys="$*" '
    BEGIN { nk = split(keys, K, " ") }
    NR == 1 { next }
    { name = pre; for (i = 1; i <= nk; i++) name = name "_" $K[i]; gsub(/[^A-Za-z0-9_.\/-]/, "_", name); print > (name ".dat") }' "$f"
}

plot() {  # name gnuplot-body [size]: writes fig/name.png and fig/name.svg
  local name=$1 body=$2 size=${3:-1200,900}
  for term in png svg; do
    if [ $term = png ]; then t="set terminal pngcairo size $size font 'Sans,11'"; else t="set terminal svg size $size font 'Sans,11' dynamic"; fi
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
  split_csv "$tab/series_mean.csv" mean 1 2 4
  lines() {  # quantity
    local q=$1 s=""
    for d in dense loose; do for p in forward reverse; do
      f=$tmp/mean_${d}_${p}_$q.dat; [ -s "$f" ] || continue
      col=$([ $d = dense ] && echo "#1f77b4" || echo "#d62728"); dt=$([ $p = forward ] && echo 1 || echo 2)
      ph=$([ $p = forward ] && echo forward || echo reversal)
      s="$s${s:+, }'$f' using 3:6 with lines lw 2 lc rgb '$col' dt $dt title '$d $ph'"
    done; done; echo "$s"
  }
  plot bulk_means "
set multiplot layout 2,2 title 'Mean of all specimens (forward solid, reversal dashed)'
set xlabel 'eps11 (%)'
set ylabel 'q/p'; plot $(lines q_over_p)
set ylabel 'void ratio e'; plot $(lines void_ratio)
set ylabel 'fabric anisotropy F11 - F22'; plot $(lines fabric_anisotropy)
set ylabel 'coordination 2M/N'; plot $(lines coordination)
unset multiplot"
fi

# ---- q/p of every specimen (scatter)
if [ -s "$tab/qp_all.csv" ]; then
  split_csv "$tab/qp_all.csv" qp 1
  s=""
  [ -s "$tmp/qp_dense.dat" ] && s="'$tmp/qp_dense.dat' using 4:5 with points pt 7 ps 0.3 lc rgb '#1f77b4' title 'dense'"
  [ -s "$tmp/qp_loose.dat" ] && s="$s${s:+, }'$tmp/qp_loose.dat' using 4:5 with points pt 7 ps 0.3 lc rgb '#d62728' title 'loose'"
  [ -z "$s" ] || plot qp_all "set xlabel 'eps11 (%)'; set ylabel 'q/p'; set title 'q/p of every specimen'; plot $s"
fi

# ---- densities of a quantity at several strains (one panel per density)
for q in particles_stress_pressure voids_rotation; do
  f=$tab/density_$q.csv; [ -s "$f" ] || continue
  split_csv "$f" dens_$q 1 3
  body="set multiplot layout 1,2 title 'density of ${q/_//} at several eps11 (forward)' noenhanced
set xlabel '${q/_//}' noenhanced; set ylabel 'probability density (count / (n bin width))'
$(awk -F, 'NR > 1 { if (lo == "" || $4 - $6 / 2 < lo) lo = $4 - $6 / 2; if (hi == "" || $4 + $6 / 2 > hi) hi = $4 + $6 / 2
  if ($5 > ymax) ymax = $5 } END { printf "set xrange [%g:%g]; set yrange [0:%g]  # one scale for both panels", lo, hi, 1.05 * ymax }' "$f")"
  for d in dense loose; do
    s=""
    for g in $(ls "$tmp"/dens_${q}_${d}_*.dat 2>/dev/null | sort -V); do  # legend in strain order
      [ -s "$g" ] || continue
      e=${g##*_${d}_}; e=${e%.dat}
      s="$s${s:+, }'$g' using 4:5 with lines lw 2 title 'eps11 = $e %'"
    done
    [ -z "$s" ] || body="$body
set title '$d'; plot $s"
  done
  name=$([ $q = particles_stress_pressure ] && echo density_particle_pressure || echo density_void_rotation)
  plot "$name" "$body
unset multiplot"
done

# ---- entropy figures from entropy-estimate's tidy CSV (OUT/<density>/entropy.csv)
# columns: quantity,snapshot,phase,strain,N,estimator,H,H_u,H_cs,H_ci_lo,H_ci_hi,H_cs_ci_lo,H_cs_ci_hi,...
for d in dense loose; do
  f=$out/$d/entropy.csv; [ -s "$f" ] || continue
  awk -F, -v pre="$tmp/ent_$d" '
    NR == 1 { next }
    { q = $1; gsub(/"/, "", q); gsub(/\//, "~", q); e = $6; gsub(/"/, "", e)
      for (i = 7; i <= 13; i++) if ($i == "") $i = "NaN"
      print 100 * $4, $7, $8, $9, $12, $13 > (pre "__" q "__" e "__" $3 ".dat") }' OFS=' ' "$f"
done
finite() { awk -v c="$2" '$c != "NaN" && $c != "nan" { f = 1 } END { exit !f }' "$1"; }  # file column: any number?
# preferred estimator per quantity for the grid: kNN for continuous data, plug-in for discrete
pick() { for e in knn kde binning plugin voronoi spacing; do ls "$tmp"/ent_*__"$1"__"$e"__*.dat >/dev/null 2>&1 && { echo $e; return; }; done; }
quantities=$(ls "$tmp" 2>/dev/null | sed -n 's/^ent_[a-z]*__\(.*\)__[a-z]*__[0-9]\.dat$/\1/p' | sort -u)
if [ -n "$quantities" ]; then
  nq=$(echo "$quantities" | wc -l); cols=5; rows=$(( (nq + cols - 1) / cols ))
  body="set multiplot layout $rows,$cols title 'H^{cs} = -KL(p || q^{cs}) against eps11 (%): dense blue, loose red; forward solid, reversal dashed' margins 0.04,0.99,0.03,0.95 spacing 0.035,0.06
unset key; set format y '%g'"
  for q in $quantities; do
    e=$(pick "$q"); s=""
    for d in dense loose; do for p in 1 2; do
      g=$tmp/ent_${d}__${q}__${e}__${p}.dat; [ -s "$g" ] && finite "$g" 4 || continue
      col=$([ $d = dense ] && echo "#1f77b4" || echo "#d62728"); dt=$([ $p = 1 ] && echo 1 || echo 2)
      s="$s${s:+, }'$g' using 1:4 with linespoints pt 7 ps 0.4 lw 1.5 lc rgb '$col' dt $dt"
    done; done
    if [ -n "$s" ]; then body="$body
set title '${q//\~//} ($e)' noenhanced; plot $s"
    else body="$body
set title '${q//\~//} ($e)' noenhanced; set label 1 'no finite H^{cs}' at graph 0.5,0.5 center
set xrange [0:1]; set yrange [0:1]; plot -1 notitle; unset label 1; set autoscale"
    fi
  done
  plot hcs_grid "set datafile separator whitespace
$body
unset multiplot" 1800,1500
  # one quantity, every estimator, with CIs
  one() {  # name quantity column title
    local name=$1 q=$2 c=$3 ttl=$4 s=""
    for d in dense loose; do for g in "$tmp"/ent_${d}__${q}__*__1.dat; do
      [ -s "$g" ] && finite "$g" "$c" || continue
      e=${g#*__${q}__}; e=${e%__1.dat}
      if [ $c = 4 ]; then s="$s${s:+, }'$g' using 1:4:5:6 with yerrorlines lw 1.5 title '$d $e'"
      else s="$s${s:+, }'$g' using 1:$c with linespoints lw 1.5 title '$d $e'"; fi
    done; done
    [ -z "$s" ] || plot "$name" "set datafile separator whitespace
set xlabel 'eps11 (%)'; set ylabel '$ttl'; set key outside right; set title '$ttl of ${q//\~//}, forward loading' noenhanced
plot $s"
  }
  one hcs_particle_deviator 'particles~stress_deviator' 4 'H^{cs}'
  one hu_particle_velocity 'particles~velocity' 3 'H^{u}'
fi
echo "figures.sh: figures in $fig/" >&2
# the report as one self-contained page, figures inlined (once the figures exist)
if [ -s "$out/report.md" ]; then python3 "$(dirname "$0")/report_html.py" "$out" && echo "figures.sh: $out/report.html" >&2; fi
