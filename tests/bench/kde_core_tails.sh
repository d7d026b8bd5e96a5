#!/bin/bash
# KDE binned core + exact tails against the exact path on the study's heavy-tailed joints (not in
# ctest): the same micro files, quantities and snapshots estimated by entropy-estimate with the
# default evaluation and with --kde-exact (KDE only, its CI replicates included, timed); prints a
# Markdown table (the one in libcore/entropy/ESTIMATORS.md, "Core + tails", and README, "The full
# study, measured"): quantity, snapshot, N, the path of the default run (tail share, grid cells),
# the two times and the speed-up, and new minus exact for H, H^cs and their CI half-widths.
#   usage: tests/bench/kde_core_tails.sh MICRO_FILE... (no file: a skip, exit 0)
#   env: BUILD (build), BOXES (the study's boxes.json; none: per-sample boxes), SNAPSHOTS (21),
#        QUANTITIES ("contacts/movement particles/velocity voids/rates")
#   e.g. BOXES=results/boxes.json tests/bench/kde_core_tails.sh results/dense/micro-0??.h5
set -euo pipefail
if [ $# -eq 0 ]; then
  echo "kde_core_tails.sh: skipped: no micro files given (usage: kde_core_tails.sh MICRO_FILE...)"
  exit 0
fi
B=${BUILD:-build}
tool="$B/bin/entropy-estimate"
[ -x "$tool" ] || cmake --build "$B" --target entropy-estimate -j2 > /dev/null
for f in "$@"; do [ -r "$f" ] || { echo "kde_core_tails.sh: $f: not readable" >&2; exit 2; }; done
boxes=()
[ -n "${BOXES:-}" ] && boxes=(--boxes "$BOXES")
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
k=0
for q in ${QUANTITIES:-contacts/movement particles/velocity voids/rates}; do
  for mode in core exact; do
    extra=()
    [ $mode = exact ] && extra=(--kde-exact)
    "$tool" -q --study "$@" --quantities "$q" --snapshots "${SNAPSHOTS:-21}" --estimators kde "${boxes[@]}" \
      --timings "${extra[@]}" -o "$W/$k-$mode.json"
  done
  k=$((k + 1))
done
/usr/bin/python3 - "$W" "$k" <<'EOF'
import json, re, sys
W, K = sys.argv[1], int(sys.argv[2])
print("| quantity | snapshot | N | path (default) | tail share | grid cells | time exact (s) | time core+tails (s) "
      "| speed-up | dH | dH^cs | CI half-width H (exact) | d half-width H | CI half-width H^cs (exact) | d half-width H^cs |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
hw = lambda ci: (ci[1] - ci[0]) / 2 if ci and None not in ci else float("nan")
for k in range(K):
    new = json.load(open(f"{W}/{k}-core.json"))["results"]
    old = json.load(open(f"{W}/{k}-exact.json"))["results"]
    for a, b in zip(new, old):
        assert (a["quantity"], a["snapshot"], a["phase"]) == (b["quantity"], b["snapshot"], b["phase"])
        m = re.search(r"binned core, (\d+) cells \(tails ([0-9.e+-]+) %", a["note"])
        path = "core + tails" if m else ("binned" if "; binned" in a["note"] else "exact")
        tail, cells = (m.group(2) + " %", f"{int(m.group(1)):,}") if m else ("-", "-")
        dcs = a["H_cs"] - b["H_cs"] if a["H_cs"] is not None and b["H_cs"] is not None else float("nan")
        print(f"| {a['quantity']} | {a['snapshot']} | {a['N']:,} | {path} | {tail} | {cells} | {b['time_s']:.1f} "
              f"| {a['time_s']:.1f} | {b['time_s'] / a['time_s']:.1f}x | {a['H'] - b['H']:+.1e} | {dcs:+.1e} "
              f"| {hw(b['H_ci']):.3g} | {hw(a['H_ci']) - hw(b['H_ci']):+.1e} | {hw(b['H_cs_ci']):.3g} "
              f"| {hw(a['H_cs_ci']) - hw(b['H_cs_ci']):+.1e} |")
EOF
