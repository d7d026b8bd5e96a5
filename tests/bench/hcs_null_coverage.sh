#!/bin/bash
# Null coverage of the H^cs intervals on the study's own data (issue 16, defect 3).
#
# A null comparison: one snapshot in the critical state (p, pooled over the specimens) against a
# q^cs built from OTHER critical-state snapshots of the same specimens, so H^cs = 0 up to the
# (small) drift of a stationary state; a 95 % interval should cover 0 about 95 % of the time.
# Pairs (nominal eps11 %): forward p = 30 | q = 22 + 25, p = 25 | q = 22 + 30, p = 22 | q = 25 + 30;
# reverse p = 1 | q = 5 + 8, p = 5 | q = 1 + 8, p = 8 | q = 1 + 5; both densities: 12 comparisons
# per quantity and family.  Each comparison runs twice, with the study's specimen resampling and
# with the old row resampling (--ci-resampling rows), same seed, same estimates.
#
# Usage: tests/bench/hcs_null_coverage.sh [BUILD_DIR] [STUDY_DIR] [ESTIMATORS] [WORK_DIR]
#   STUDY_DIR holds dense/micro-*.h5 and loose/micro-*.h5 (default results/, `make study`; the
#   8 + 8 study: make BUILD=build OUT=/tmp/s8 SPECIMENS=8), ESTIMATORS default
#   plugin,binning,kde,spacing,knn; WORK_DIR keeps the JSON (default: a temporary folder; reruns
#   skip the runs already there). PAIRS="phase:p:q,q ..." replaces the null pairs (other strains);
#   MODES="specimens" runs the study's specimen resampling only (default "specimens rows").
# Prints a Markdown table: family x quantity, "specimens k/n | rows k/n" = comparisons whose
# interval covers 0 (n < 12 where H^cs or its interval is undefined, e.g. binned KL = inf).
set -euo pipefail
build=${1:-build}
study=${2:-results}
estimators=${3:-plugin,binning,kde,spacing,knn}
work=${4:-}
tool="$build/bin/entropy-estimate"
[ -x "$tool" ] || cmake --build "$build" --target entropy-estimate -j2 > /dev/null
shopt -s nullglob
dense=("$study"/dense/micro-*.h5)
loose=("$study"/loose/micro-*.h5)
if [ ${#dense[@]} -eq 0 ] || [ ${#loose[@]} -eq 0 ]; then
  echo "hcs_null_coverage: no micro files in $study/{dense,loose}: run make study first (skipped)" >&2
  exit 0
fi
if [ -z "$work" ]; then work=$(mktemp -d); trap 'rm -rf "$work"' EXIT; else mkdir -p "$work"; fi

# the study's shared boxes (as the Makefile does), then the null runs, two at a time
"$tool" -q --boxes-from "${dense[@]}" "${loose[@]}" -o "$work/boxes.json"
# PAIRS (env): phase:p strain:q strains, space separated
pairs=${PAIRS:-"1:30:22,25 1:25:22,30 1:22:25,30 2:1:5,8 2:5:1,8 2:8:1,5"}
frame_of() {  # frame index of phase $2 at nominal strain $3 % in micro file $1
  /usr/bin/python3 - "$1" "$2" "$3" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r"); ph = f["micro/phase"][:]; e = 100 * f["micro/strain"][:, 0]
k = [i for i in range(len(ph)) if ph[i] == int(sys.argv[2])]
best = min(k, key=lambda i: abs(e[i] - float(sys.argv[3]))) if k else None
if best is None or abs(e[best] - float(sys.argv[3])) >= 0.01:
    sys.exit(f"hcs_null_coverage: {sys.argv[1]}: no phase-{sys.argv[2]} snapshot at {sys.argv[3]} %; "
             "give the null pairs of this study in PAIRS (phase:p:q,q ...)")
print(best)
PY
}
jobs=()
for d in dense loose; do
  if [ $d = dense ]; then files=("${dense[@]}"); else files=("${loose[@]}"); fi
  for p in $pairs; do
    IFS=: read -r ph pe qe <<< "$p"
    k=$(frame_of "${files[0]}" "$ph" "$pe")
    win=$(echo "$qe" | sed 's/\([0-9.]*\)/\1:\1/g')  # 22,25 -> 22:22,25:25
    for mode in ${MODES:-specimens rows}; do
      out="$work/$d-$ph-$pe-$mode.json"
      [ -s "$out" ] && continue
      jobs+=("$tool -q --study ${files[*]} --snapshots $k --estimators $estimators --boxes $work/boxes.json --cs-forward $win --cs-reverse $win --ci-resampling $mode -o $out")
    done
  done
done
t0=$(date +%s)
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} bash -c '{} 2>/dev/null'
echo "hcs_null_coverage: ${#jobs[@]} runs in $(( $(date +%s) - t0 )) s (${#dense[@]} + ${#loose[@]} specimens, $estimators)" >&2

/usr/bin/python3 - "$work" "$estimators" <<'PY'
import glob, json, os, sys
from collections import defaultdict
work, fams = sys.argv[1], sys.argv[2].split(",")
cov = defaultdict(lambda: [0, 0])  # (mode, quantity, family) -> [covered, total]
est = defaultdict(list)            # (quantity, family) -> [(H^cs, half-width)] of the specimen runs
units = set()
for path in sorted(glob.glob(f"{work}/*-*-*-*.json")):
    mode = os.path.basename(path).rsplit("-", 1)[1][:-5]
    d = json.load(open(path))
    units.add(d["parameters"]["resolved"]["ci_resampling"]["unit"])
    for r in d["results"]:
        ci = r["H_cs_ci"]
        if ci is None: continue
        c = cov[(mode, r["quantity"], r["estimator"])]
        c[0] += ci[0] <= 0 <= ci[1]; c[1] += 1
        if mode == "specimens": est[(r["quantity"], r["estimator"])].append((r["H_cs"], (ci[1] - ci[0]) / 2))
quants = sorted({q for (_, q, _) in cov})
# an estimator bias, not a resampling question: every null estimate on one side of 0 and their
# mean beyond half the mean half-width (marked *, left out of the last summary line)
def biased(q, f):
    v = est.get((q, f), [])
    if len(v) < 4: return False
    m = sum(h for h, _ in v) / len(v); w = sum(x for _, x in v) / len(v)
    return (all(h > 0 for h, _ in v) or all(h < 0 for h, _ in v)) and abs(m) > w / 2
fmt = lambda c: f"{c[0]}/{c[1]}" if c else "-"
modes = [m for m in ("specimens", "rows") if any(k[0] == m for k in cov)]  # the resampling modes that ran
def cell(q, f):
    got = [cov.get((m, q, f)) for m in modes]
    if not any(got): return "-"
    return " \\| ".join(fmt(c) for c in got) + (" *" if biased(q, f) else "")
print("H^cs null coverage at 95 %: covered/comparisons, " + " | ".join(
      {"specimens": "specimen resampling", "rows": "row resampling"}[m] for m in modes) +
      f" (resampling units used: {', '.join(sorted(units))}); * = estimator bias (every null H^cs on "
      "one side of 0, |mean| > half the mean half-width)\n")
print("| quantity | " + " | ".join(fams) + " |")
print("|---|" + "---|" * len(fams))
for q in quants:
    print(f"| {q} | " + " | ".join(cell(q, f) for f in fams) + " |")
def total(mode, f, skip_biased=False):
    return [sum(v[i] for (m, q, ff), v in cov.items() if m == mode and ff == f and not (skip_biased and biased(q, ff)))
            for i in (0, 1)]
frac = lambda c: f"{c[0]}/{c[1]} = {c[0] / max(c[1], 1):.2f}"
print("| all quantities | " + " | ".join("**" + " \\| ".join(frac(total(m, f)) for m in modes) + "**" for f in fams) + " |")
print("| without * | " + " | ".join(" \\| ".join(frac(total(m, f, True)) for m in modes) for f in fams) + " |")
def grand(mode, skip):
    return [sum(total(mode, f, skip)[i] for f in fams) for i in (0, 1)]
print("\nall families: " + ", ".join(f"{m} {frac(grand(m, False))}" for m in modes))
print("all families without the * cells: " + ", ".join(f"{m} {frac(grand(m, True))}" for m in modes))
print("\nmean null H^cs [mean half-width of its interval], specimen runs:\n")
print("| quantity | " + " | ".join(fams) + " |")
print("|---|" + "---|" * len(fams))
for q in quants:
    row = []
    for f in fams:
        v = est.get((q, f), [])
        row.append(f"{sum(h for h, _ in v) / len(v):+.4f} [{sum(x for _, x in v) / len(v):.4f}]" if v else "-")
    print(f"| {q} | " + " | ".join(row) + " |")
PY
