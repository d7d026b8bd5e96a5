#!/bin/bash
# Speed against error (issue 3): forward loading to 30 % of SEVERAL specimens at several inertial
# numbers I and stiffnesses kappa = kn/p0. For each setting: CPU seconds and peak memory per
# specimen, and the error of the critical-state q/p and e (means over eps11 = 20-30 %) against
# the slowest, stiffest setting ON THE SAME SPECIMEN, averaged over the specimens (with the
# spread between specimens, which is the noise floor: a 20-30 % mean of one 676-disk specimen
# wanders by a few 0.01 in q/p from setting to setting). Prints a markdown table and draws
# error against cost (gnuplot, SVG) when gnuplot is installed.
#   usage: tests/bench/dem_speed_error.sh [BUILD_DIR] [SPECIMENS=3] ["I list"] ["kappa list"] [preset] [OUT.svg]
#   the reference is the LAST I and the LAST kappa of the lists (default 1e-4, 1e4)
set -euo pipefail
B=${1:-build}
NS=${2:-3}
IS=${3:-"1e-2 3e-3 1e-3 3e-4 1e-4"}
KS=${4:-"1e2 1e3 1e4"}
PRESET=${5:-dense}
SVG=${6:-dem_speed_error.svg}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
IREF=$(echo "$IS" | awk '{print $NF}')
KREF=$(echo "$KS" | awk '{print $NF}')
: > "$W/rows"
for s in $(seq "$NS"); do
  A=$W/a$s.h5
  "$B/bin/gen-assembly" -q --preset "$PRESET" --seed "$s" -o "$A"
  for k in $KS; do for i in $IS; do
    /usr/bin/time -f "%U %S %M" -o "$W/t" "$B/bin/biaxial-load" -q "$A" -o "$W/o.h5" -I "$i" --kappa "$k" \
      --no-reverse --snapshots-forward 0,30 --movement-increment 0 --series-every 200
    read -r us ss mem < "$W/t"
    read -r qp e _ sm sx _ < <("$B/bin/dem_series_stats" "$W/o.h5" 1 0.2 0.3)
    cpu=$(awk -v u="$us" -v s="$ss" 'BEGIN{print u + s}')
    echo "$s $i $k $cpu $mem $qp $e $sm $sx" >> "$W/rows"
    echo "specimen $s I=$i kappa=$k cpu=${cpu}s q/p=$qp e=$e servo mean=$sm max=$sx" >&2
  done; done
done
# per setting: errors against the reference of the same specimen, then mean and sd over specimens
awk -v iref="$IREF" -v kref="$KREF" '
  { key = $2 " " $3; s = $1; cpu[key] += $4; mem[key] = ($5 > mem[key] ? $5 : mem[key]);
    qp[s, key] = $6; e[s, key] = $7; sm[key] += $8; sx[key] = ($9 > sx[key] ? $9 : sx[key]);
    n[key]++; if (!(key in seen)) { seen[key] = 1; order[++no] = key }; spec[s] = 1 }
  END {
    ref = iref " " kref
    print "| I | kappa | CPU s per specimen | peak RSS MB | error q/p (mean +- sd) | error e (mean +- sd) | servo mean abs | servo max abs |"
    print "|---|---|---|---|---|---|---|---|"
    for (o = 1; o <= no; o++) {
      key = order[o]; m = 0; dq = dq2 = de = de2 = 0
      for (s in spec) { a = qp[s, key] - qp[s, ref]; b = e[s, key] - e[s, ref]; dq += a; dq2 += a * a; de += b; de2 += b * b; m++ }
      dq /= m; de /= m
      sq = (m > 1) ? sqrt((dq2 - m * dq * dq) / (m - 1)) : 0; se = (m > 1) ? sqrt((de2 - m * de * de) / (m - 1)) : 0
      split(key, ik, " ")
      printf "| %s | %s | %.1f | %.1f | %+.4f +- %.4f | %+.4f +- %.4f | %.4f | %.4f |\n", ik[1], ik[2], cpu[key] / n[key], mem[key] / 1024, dq, sq, de, se, sm[key] / n[key], sx[key]
      printf "%s %s %.3f %.5f %.5f %.5f %.5f\n", ik[1], ik[2], cpu[key] / n[key], dq, sq, de, se > "'"$W/plot"'"
    }
  }' "$W/rows"
echo
echo "$NS $PRESET specimens (seeds 1..$NS), forward phase; reference I = $IREF, kappa = $KREF on the same specimen."
echo "command: tests/bench/dem_speed_error.sh $B $NS \"$IS\" \"$KS\" $PRESET"
if command -v gnuplot >/dev/null; then
  for k in $KS; do awk -v k="$k" '$2 == k && !($1 == "'"$IREF"'" && $2 == "'"$KREF"'")' "$W/plot" > "$W/k$k"; done
  {
    echo "set terminal svg size 900,420 font 'sans,12'; set output '$SVG'"
    echo "set multiplot layout 1,2 title 'Speed against error: $NS $PRESET specimens, reference I = $IREF, kappa = $KREF'"
    echo "set logscale xy; set xlabel 'CPU s per specimen (forward to 30 %)'; set grid; set key top right"
    echo "set ylabel '|error| of critical-state q/p'"
    printf "plot "; for k in $KS; do printf "'%s' u 3:(abs(\$4)+1e-4) w lp pt 7 t 'kappa %s', " "$W/k$k" "$k"; done; echo "1/0 notitle"
    echo "set ylabel '|error| of critical-state e'"
    printf "plot "; for k in $KS; do printf "'%s' u 3:(abs(\$6)+1e-5) w lp pt 7 t 'kappa %s', " "$W/k$k" "$k"; done; echo "1/0 notitle"
    echo "unset multiplot"
  } | gnuplot && echo "figure: $SVG"
fi
