#!/usr/bin/env bash
# Figures of a study run (study.md section 7) from the tables written by study-report and
# entropy-estimate: PNG and SVG with gnuplot. Usage: scripts/figures.sh OUT_DIR
set -euo pipefail
out=${1:?usage: figures.sh OUT_DIR}
tab=$out/tables; fig=$out/figures; tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mkdir -p "$fig"; fig=$(cd "$fig" && pwd)  # absolute: gnuplot runs inside $tmp (see plot)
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
  # gnuplot runs inside $tmp on relative data file names: the SVG's element titles quote the plot
  # commands, and the temporary folder's random name must not reach the figures (same input, same bytes)
  local name=$1 body=${2//"$tmp/"/} size=${3:-1200,900}
  for term in png svg; do
    if [ $term = png ]; then t="set terminal pngcairo size $size font 'Sans,11'"; else t="set terminal svg size $size font 'Sans,11' dynamic"; fi
    (cd "$tmp" && gnuplot) <<GP
$t
set output '$fig/$name.$term'
set datafile separator ','
set grid
$body
GP
  done
}

# gnuplot clauses for each density and phase of one quantity: PREFIX QUANTITY CLAUSE reads
# $tmp/PREFIX_<density>_<phase>_QUANTITY.dat; in CLAUSE @F is that file, @C the density's colour
# (dense blue, loose red), @D the phase's dash (forward solid, reverse dashed), @P its point type
# (forward circle, reverse triangle). Clauses joined by ", "; nothing when no file exists.
series() {
  local prefix=$1 q=$2 clause=$3 s="" f x
  for d in dense loose; do for p in forward reverse; do
    f=$tmp/${prefix}_${d}_${p}_$q.dat; [ -s "$f" ] || continue
    x=${clause//@F/$f}; x=${x//@C/$([ $d = dense ] && echo "#1f77b4" || echo "#d62728")}
    x=${x//@D/$([ $p = forward ] && echo 1 || echo 2)}; x=${x//@P/$([ $p = forward ] && echo 6 || echo 8)}
    s="$s${s:+, }$x"
  done; done; echo "$s"
}

# the snapshots' bulk measures (snapshot_bulk.csv), for the bulk figure's points and the network figure
[ ! -s "$tab/snapshot_bulk.csv" ] || split_csv "$tab/snapshot_bulk.csv" snap 1 2 4

# ---- bulk means: q/p, e, fabric anisotropy, coordination vs eps11 (dense/loose, both phases), band = +-1 sd;
# points: the same measures at the snapshots, the network the micro quantities come from
if [ -s "$tab/series_mean.csv" ]; then
  split_csv "$tab/series_mean.csv" mean 1 2 4
  lines() {  # quantity: band and mean line of the series, then the snapshot points (+- sd over specimens)
    local s pts
    s=$(series mean "$1" "'@F' using 3:(\$6 - \$7):(\$6 + \$7) with filledcurves fs transparent solid 0.15 noborder lc rgb '@C', '@F' using 3:6 with lines lw 2 lc rgb '@C' dt @D")
    pts=$(series snap "$1" "'@F' using 3:6:7 with yerrorbars pt @P ps 0.7 lw 1 lc rgb '@C'")
    echo "$s${pts:+, $pts}"
  }
  # specimens per density: distinct specimen ids of qp_all.csv
  nspec() { [ -s "$tab/qp_all.csv" ] && awk -F, -v d="$1" 'NR > 1 && $1 == d && !($2 in s) { s[$2]; n++ } END { print n + 0 }' "$tab/qp_all.csv" || echo "?"; }
  # coordination: the isotropic start (2M/N ~ 4) would squash the rest, so the range is that of the bins and
  # snapshots beyond eps11 = 0.5 % (mean +- sd, widened by a tenth); the first points are then named in a label
  crange=$(awk -F, 'FNR > 1 && $4 == "coordination" { if ($3 > 0.5) { lo = (lo == "" || $6 - $7 < lo) ? $6 - $7 : lo; hi = (hi == "" || $6 + $7 > hi) ? $6 + $7 : hi }
      else if ($6 > top) { top = $6; at = $3 } }
    END { if (lo == "") exit; m = 0.1 * (hi - lo); printf "set yrange [%g:%g]", lo - m, hi + m
          if (top > hi + m) printf "; set label 1 \"off scale: 2M/N = %.2f at eps11 = %g %%\" at graph 0.98,0.93 right", top, at }' \
    "$tab/series_mean.csv" $([ ! -s "$tab/snapshot_bulk.csv" ] || echo "$tab/snapshot_bulk.csv"))
  plot bulk_means "
set multiplot layout 2,2 title \"Mean over specimens ($(nspec dense) dense blue, $(nspec loose) loose red; forward solid, reversal dashed); band: +- 1 sd of the samples in a strain bin\\npoints: the snapshots, +- 1 sd over specimens\" noenhanced
unset key
set xlabel 'eps11 (%)'
set ylabel 'q/p'; plot $(lines q_over_p)
set ylabel 'void ratio e'; plot $(lines void_ratio)
set ylabel 'fabric anisotropy F11 - F22'; plot $(lines fabric_anisotropy)
set ylabel 'coordination 2M/N'; $crange; plot $(lines coordination)
unset multiplot"
fi

# ---- the contact network at the snapshots: coordination of the non-rattlers and rattler fraction
if [ -s "$tab/snapshot_bulk.csv" ]; then
  net() { series snap "$1" "'@F' using 3:6:7 with yerrorlines pt 7 ps 0.5 lw 1.5 dt @D lc rgb '@C'"; }  # means, bars +- sd
  plot network_snapshots "
set multiplot layout 1,2 title 'The contact network at the snapshots (dense blue, loose red; forward solid, reversal dashed; bars = +- 1 sd over specimens)' noenhanced
unset key
set xlabel 'eps11 (%)'
set ylabel \"coordination of the non-rattlers 2M'/N'\" noenhanced; plot $(net coordination_rattler_free)
set ylabel \"rattler fraction (N - N')/N\" noenhanced; plot $(net rattler_fraction)
unset multiplot" 1200,500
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
# columns: quantity,snapshot,phase,strain,N,estimator,H,H_u,H_cs,H_ci_lo,H_ci_hi,H_cs_ci_lo,H_cs_ci_hi,outside_omega,flag
# .dat columns: 1 strain %, 2 H, 3 H_u, 4 H_cs, 5-6 H_cs CI, 7 -inf mark (1 where the flag says KL = +inf), 8-9 H CI
for d in dense loose; do
  f=$out/$d/entropy.csv; [ -s "$f" ] || continue
  awk -F, -v pre="$tmp/ent_$d" '
    NR == 1 { next }
    { q = $1; gsub(/"/, "", q); gsub(/\//, "~", q); e = $6; gsub(/"/, "", e)
      for (i = 7; i <= 13; i++) if ($i == "" || $i ~ /nan/) $i = "NaN"
      print 100 * $4, $7, $8, $9, $12, $13, ($9 == "NaN" && $0 ~ /KL = \+inf/) ? 1 : 0, $10, $11 > (pre "__" q "__" e "__" $3 ".dat") }' OFS=' ' "$f"
done
finite() { awk -v c="$2" '$c != "NaN" { f = 1 } END { exit !f }' "$1"; }  # file column: any number?
# preferred estimator per quantity for the grid: kNN for continuous data, plug-in for discrete
pick() { for e in knn kde binning plugin voronoi spacing; do ls "$tmp"/ent_*__"$1"__"$e"__*.dat >/dev/null 2>&1 && { echo $e; return; }; done; }
quantities=$(ls "$tmp" 2>/dev/null | sed -n 's/^ent_[a-z]*__\(.*\)__[a-z]*__[0-9]\.dat$/\1/p' | sort -u)
if [ -n "$quantities" ]; then
  nq=$(echo "$quantities" | wc -l); cols=5; rows=$(( (nq + cols - 1) / cols ))
  grid=""
  for q in $quantities; do e=$(pick "$q"); grid="$grid $(ls "$tmp"/ent_*__"${q}"__"${e}"__*.dat)"; done
  # one robust y-range for every panel: the 5-95 % quantiles of all finite H_cs of the grid (the first snapshots, far from q_cs, are about
  # a tenth of the points and would otherwise set the scale), widened by a quarter and to
  # hold 0 (the critical state); points beyond it are drawn on the edge as open triangles
  read -r ylo yhi < <(awk '$4 != "NaN" { print $4 }' $grid | sort -g | awk '{ v[NR] = $1 }
    END { lo = v[int(0.05 * NR) + 1]; hi = v[int(0.95 * NR) + 1]; if (lo > 0) lo = 0; if (hi < 0) hi = 0
          m = 0.25 * (hi - lo); if (m == 0) m = 0.1; print lo - m, hi + m }')
  # .clip columns: 1 strain, 2 H_cs clipped to the range, 3-4 CI clipped, 5 below-range mark, 6 above-range mark,
  # 7 -inf mark, 8 no-estimate mark (both on the bottom edge)
  for g in $grid; do
    awk -v lo="$ylo" -v hi="$yhi" 'function c(v) { return v == "NaN" ? "NaN" : (v < lo ? lo : (v > hi ? hi : v)) }
      { v = $4
        print $1, c(v), c($5), c($6), (v != "NaN" && v < lo) ? lo : "NaN", (v != "NaN" && v > hi) ? hi : "NaN",
              (v == "NaN" && $7 == 1) ? lo : "NaN", (v == "NaN" && $7 != 1) ? lo : "NaN" }' "$g" > "${g%.dat}.clip"
  done
  [ $((nq % cols)) -ne 0 ] || rows=$((rows + 1))  # a free slot for the marker key
  body="set multiplot layout $rows,$cols title 'H_cs = -KL(p || q_cs) in nats against eps11 (%): dense blue, loose red; forward solid, reversal dashed; band = 95 % CI; common y-range (5-95 % quantiles of all panels, widened); lines run to the edge marker of an off-scale point' noenhanced margins 0.055,0.99,0.03,0.95 spacing 0.035,0.05
unset key; set format y '%g'; set yrange [$ylo:$yhi]; set xrange [*:*]"
  i=0
  for q in $quantities; do
    e=$(pick "$q"); s=""; i=$((i + 1))
    yl=$([ $(( (i - 1) % cols )) = 0 ] && echo "set ylabel 'H_cs (nats)' noenhanced" || echo "unset ylabel")  # first column only
    for d in dense loose; do for p in 1 2; do
      g=$tmp/ent_${d}__${q}__${e}__${p}.clip; [ -s "$g" ] || continue
      col=$([ $d = dense ] && echo "#1f77b4" || echo "#d62728"); dt=$([ $p = 1 ] && echo 1 || echo 2)
      s="$s${s:+, }'$g' using 1:3:4 with filledcurves fs transparent solid 0.12 noborder lc rgb '$col'"
      s="$s, '$g' using 1:2 with linespoints pt 7 ps 0.4 lw 1.5 lc rgb '$col' dt $dt"
      s="$s, '$g' using 1:5 with points pt 10 ps 1.4 lw 1.5 lc rgb '$col', '$g' using 1:6 with points pt 8 ps 1.4 lw 1.5 lc rgb '$col'"
      s="$s, '$g' using 1:7 with points pt 2 ps 1.4 lw 2 lc rgb '$col', '$g' using 1:8 with points pt 6 ps 1.2 lw 1.5 lc rgb '$col'"
    done; done
    body="$body
set title '${q//\~//} ($e)' noenhanced; $yl; plot 0 lc rgb '#888888' dt 3 lw 1, $s"
  done
  # the last row: the key to the markers, once for the whole grid
  body="$body
unset title; unset ylabel; unset border; unset tics; unset grid; set xrange [0:1]; set yrange [0:1]
set label 11 'markers on the panel edge:' at graph 0,0.85 left
set label 12 'open triangle down / up = H_cs below / above the common y-range (value off scale)' at graph 0,0.65 left noenhanced
set label 13 'cross x = H_cs = -inf (p has mass where q_cs has none)' at graph 0,0.45 left noenhanced
set label 14 'open circle = H_cs not estimated (no q_cs or too few values)' at graph 0,0.25 left noenhanced
plot -1 notitle"
  plot hcs_grid "set datafile separator whitespace
$body
unset multiplot" 1800,$((300 * rows + 80))
  # one quantity, every estimator of the forward phase; colour = estimator, dash = density, band = 95 % CI
  one() {  # name quantity measure(H_cs|H_u) -> H_cs: column 4, CI 5-6; H_u: column 3, CI = H's CI shifted by H_u - H
    local name=$1 q=$2 m=$3 s="" note="" k=0 ests
    local pal=("#1f77b4" "#ff7f0e" "#2ca02c" "#9467bd" "#8c564b" "#e377c2" "#17becf" "#bcbd22")
    ests=$(ls "$tmp"/ent_*__"${q}"__*__1.dat 2>/dev/null | sed "s/.*__${q}__\(.*\)__1\.dat/\1/" | sort -u)
    for e in $ests; do
      col=${pal[$((k % ${#pal[@]}))]}; k=$((k + 1))
      for d in dense loose; do
        g=$tmp/ent_${d}__${q}__${e}__1.dat; [ -s "$g" ] || continue
        awk -v m="$m" '{ if (m == "H_cs") print $1, $4, $5, $6; else print $1, $3, ($8 == "NaN" ? "NaN" : $8 - $2 + $3), ($9 == "NaN" ? "NaN" : $9 - $2 + $3) }' "$g" > "$g.$m"
        finite "$g.$m" 2 || { note="$note${note:+; }$d $e: no finite $m (left out)"; continue; }  # no empty series in the key
        miss=$(awk '$2 == "NaN" { n++ } END { print n + 0 }' "$g.$m"); all=$(wc -l < "$g.$m")
        ninf=$(awk -v m="$m" 'm == "H_cs" && $4 == "NaN" && $7 == 1 { n++ } END { print n + 0 }' "$g")
        [ "$miss" = 0 ] || note="$note${note:+; }$d $e: $miss of $all strains without a finite value ($ninf of them -inf)"
        dt=$([ $d = dense ] && echo 1 || echo 2)
        s="$s${s:+, }'$g.$m' using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '$col' notitle"
        s="$s, '$g.$m' using 1:2 with linespoints pt 7 ps 0.5 lw 1.8 dt $dt lc rgb '$col' title '$d $e'"
      done
    done
    [ -n "$s" ] || return 0
    [ -n "$note" ] || note="every strain has a finite value"
    [ "$m" = H_cs ] && ttl='H_cs = -KL(p || q_cs) (nats)' || ttl='H_u = H - log vol(Omega) (nats)'
    plot "$name" "set datafile separator whitespace
set xlabel 'eps11 (%)'; set ylabel '$ttl' noenhanced; set key outside right; set bmargin 7
set title '$ttl of ${q//\~//}, forward loading; colour = estimator, solid dense, dashed loose, band = 95 % CI' noenhanced
set label 1 'gaps$([ $m = H_cs ] && echo ' (-inf = p has mass where q_cs has none)'): $note' at screen 0.01,0.02 left noenhanced font ',9'
plot $s" 1400,800
  }
  one hcs_particle_deviator 'particles~stress_deviator' H_cs
  one hu_particle_velocity 'particles~velocity' H_u
fi
echo "figures.sh: figures in $fig/" >&2
# the report as one self-contained page, figures inlined (once the figures exist)
if [ -s "$out/report.md" ]; then python3 "$(dirname "$0")/report_html.py" "$out" && echo "figures.sh: $out/report.html" >&2; fi
