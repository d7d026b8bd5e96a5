#!/usr/bin/env bash
# The fanned-out entropy stage, timed piece by piece (README "Running on a cluster"): the study
# Makefile's own entropy recipes (boxes.json, ENTROPY_PIECES pieces per density, the merge) on the
# micro files of a study output, every heavy recipe through study_timed_run.sh (wall and CPU-s of
# each process, inside its job step when RUN is srun). Prints, per split, one row per piece with
# its quantities, both densities' wall and CPU-s, then the critical path (largest piece + merge),
# the sum of CPU-s and make's wall; and checks that every split's entropy.json/csv equal the
# first split's outside provenance.
#
# usage: entropy_fanout.sh BUILD [STUDY_OUT]
#   STUDY_OUT: an output of make study (its dense/ and loose/ micro-*.h5; nothing in it is
#   written); without it a tiny study is made in a temporary folder first.
# env: SPLITS="1 26" (ENTROPY_PIECES values, or NxM for N pieces x M snapshot blocks,
#      ENTROPY_SNAPSHOT_BLOCKS; 1 = one process per density), JOBS=2 (make -j),
#      RUN="" (e.g. "srun -n1 -c1 --exact" inside a Slurm allocation), ESTIMATORS (default the
#      small scale's six families; ESTIMATORS_TINY for the tiny study, default its five),
#      SCALE=small (the study's scale: its q^cs windows),
#      KEEP=DIR (keep the work folders there)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
[ $# -ge 1 ] && [ $# -le 2 ] || { echo "usage: entropy_fanout.sh BUILD [STUDY_OUT]" >&2; exit 2; }
build=$(cd "$1" && pwd)
SPLITS=${SPLITS:-1 26}
JOBS=${JOBS:-2}
RUN=${RUN:-}
ESTIMATORS=${ESTIMATORS:-plugin,binning,kde,spacing,voronoi,knn}
SCALE=${SCALE:-small}
work=${KEEP:-$(mktemp -d)}
mkdir -p "$work"
[ -n "${KEEP:-}" ] || trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
mk() { make --no-print-directory -C "$src" -f Makefile BUILD="$build" -o build -o deps "$@"; }

if [ $# -eq 2 ]; then
  study=$(cd "$2" && pwd)
else
  study=$work/tiny
  echo "entropy_fanout: making a tiny study in $study" >&2
  mk -j "$JOBS" SCALE=tiny OUT="$study" "$study/dense/micro-001.h5" "$study/dense/micro-002.h5" \
    "$study/loose/micro-001.h5" "$study/loose/micro-002.h5" > "$work/tiny.log" 2>&1
  ESTIMATORS=${ESTIMATORS_TINY:-plugin,binning,kde,spacing,knn}
  SCALE=tiny
fi
n=$(ls "$study"/dense/micro-*.h5 | wc -l)
[ "$n" -gt 0 ] && [ "$n" -eq "$(ls "$study"/loose/micro-*.h5 | wc -l)" ] ||
  { echo "entropy_fanout: $study: expected as many dense/ as loose/ micro-*.h5 files" >&2; exit 1; }
echo "entropy_fanout: $n + $n specimens from $study (SCALE=$SCALE), estimators $ESTIMATORS, make -j $JOBS, RUN='$RUN'"

first=
for split in $SPLITS; do
  case $split in *x*) ;; *) split=${split}x1 ;; esac
  out=$work/split-$split
  mkdir -p "$out/dense" "$out/loose"
  old=()
  for d in dense loose; do
    for f in "$study/$d"/micro-*.h5; do ln -sf "$f" "$out/$d/"; old+=(-o "$out/$d/$(basename "$f")"); done
  done
  times=$out/times.txt; : > "$times"
  t0=$(date +%s.%N)
  STUDY_TIMES=$times mk -j "$JOBS" SCALE="$SCALE" OUT="$out" SPECIMENS="$n" ESTIMATORS="$ESTIMATORS" ENTROPY_PIECES="${split%x*}" ENTROPY_SNAPSHOT_BLOCKS="${split#*x}" \
    RUN="$RUN bash $here/study_timed_run.sh" "${old[@]}" "$out/dense/entropy.json" "$out/loose/entropy.json" > "$out/make.log" 2>&1 ||
    { cat "$out/make.log" >&2; exit 1; }
  t1=$(date +%s.%N)
  # the merge is not a RUN recipe (it is light): timed here on the same pieces
  merge_s=()
  for d in dense loose; do
    pieces=$(ls "$out/$d/entropy-pieces/"*-of-"$split".json)
    m0=$(date +%s.%N)
    "$build/bin/entropy-estimate" -q --merge $pieces -o "$out/$d/merge-again.json"
    merge_s+=("$(echo "$(date +%s.%N) - $m0" | bc)")
  done
  "$py" - "$out" "$split" "$(echo "$t1 - $t0" | bc)" "${merge_s[@]}" <<'PY'
import json, sys, os
out, split, make_wall, m_dense, m_loose = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
whole = split == "1x1"
rows = {}
boxes = None
for line in open(os.path.join(out, "times.txt")):
    stage, wall, cpu, target = line.split(None, 3)
    target = target.strip()
    if target.endswith("boxes.json"):
        boxes = (float(wall), float(cpu)); continue
    d = "dense" if "/dense/" in target else "loose"
    k = os.path.basename(target).split("-of-")[0]  # K.J: quantities K, snapshot block J
    p = json.load(open(target))["piece"]
    q = p["quantities"]
    if p["snapshots"]["count"] > 1:
        f = p["snapshots"]["frames"]
        q = [x + (f" frames {f[0]}-{f[-1]}" if f else " (no frames)") for x in q]
    rows.setdefault(k, {"q": q})[d] = (float(wall), float(cpu))
print(f"\nENTROPY_PIECES x ENTROPY_SNAPSHOT_BLOCKS = {split}: boxes.json {boxes[0]:.1f} s wall, {boxes[1]:.1f} CPU-s")
print("| piece | quantities | dense wall s | dense CPU-s | loose wall s | loose CPU-s |")
print("|---|---|---|---|---|---|")
order = sorted(rows, key=lambda k: -max(rows[k]["dense"][0], rows[k]["loose"][0]))
for k in order:
    r = rows[k]
    q = f"all {len(r['q'])}" if whole else ", ".join(x.split("/")[-1] for x in r["q"])
    print(f"| {k} of {split} | {q} | {r['dense'][0]:.1f} | {r['dense'][1]:.1f} | {r['loose'][0]:.1f} | {r['loose'][1]:.1f} |")
cpu = sum(r[d][1] for r in rows.values() for d in ("dense", "loose"))
big = max(r[d][0] for r in rows.values() for d in ("dense", "loose"))
print(f"sum {cpu:.1f} CPU-s over {2 * len(rows)} pieces; largest piece {big:.1f} s wall; merge {m_dense:.2f} / {m_loose:.2f} s "
      f"(dense / loose); critical path on >= {2 * len(rows)} CPUs: boxes {boxes[0]:.1f} + {big:.1f} + {max(m_dense, m_loose):.2f} = "
      f"{boxes[0] + big + max(m_dense, m_loose):.1f} s; make wall here {make_wall:.1f} s")
PY
  strip() { sed '/^ "provenance": \[/,/^ \],$/d' "$1" | sed "s#$2/##g"; }
  for d in dense loose; do
    if [ -z "$first" ]; then continue; fi
    cmp -s <(strip "$first/$d/entropy.json" "$first") <(strip "$out/$d/entropy.json" "$out") &&
      cmp -s "$first/$d/entropy.csv" "$out/$d/entropy.csv" ||
      { echo "entropy_fanout: $d: split $split differs from ${first##*-} outside provenance" >&2; exit 1; }
    echo "$d: split $split output equals split ${first##*-}'s outside provenance (JSON and CSV)"
  done
  [ -n "$first" ] || first=$out
done
