#!/usr/bin/env bash
# The golden test: run the tiny pipeline with the tools of BIN_DIR in a mktemp folder and compare
# a canonical digest of every output (canon.py: content without provenance, per HDF5 object,
# per JSON key) with the checked-in list.
#   dem        gen-assembly + biaxial-load (stages.sh dem_stage)          -> digests-dem.txt
#   downstream topo-voids ... study-report on the checked-in fixture/     -> digests.txt
#              (the fixture keeps these digests still when the DEM's rounding changes)
# usage: run.sh check|update dem|downstream BIN_DIR [--keep DIR]
#   check   exit 0 when every digest matches; else the changed objects, exit 1
#   update  rewrite the list from BIN_DIR's outputs (an intended change: say why in the commit)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3; [ -x "$py" ] || py=python3
usage() { echo "usage: run.sh check|update dem|downstream BIN_DIR [--keep DIR]" >&2; exit 2; }
[ $# -ge 3 ] || usage
mode=$1 list=$2 BIN=$(cd "$3" && pwd) keep=
shift 3
[ $# -eq 0 ] || { [ "$1" = --keep ] && [ $# -eq 2 ] && keep=$2; } || usage
case $mode in check|update) ;; *) usage ;; esac
case $list in dem) file=$here/digests-dem.txt ;; downstream) file=$here/digests.txt ;; *) usage ;; esac
command -v h5dump >/dev/null || { echo "run.sh: h5dump missing (hdf5-tools)" >&2; exit 2; }
# shellcheck source=stages.sh
source "$here/stages.sh"

work=$(mktemp -d) new=$(mktemp); trap 'rm -rf "$work" "$new" "$work.log"' EXIT
cd "$work"
inputs=" "
if [ "$list" = downstream ]; then
  for s in "${GOLDEN_SPECIMENS[@]}"; do
    d=${s%/*} k=${s#*/}
    mkdir -p "$d"; cp "$here/fixture/$d/traj-$k.h5" "$d/"; inputs+="$d/traj-$k.h5 "
  done
fi
start=$(date +%s)
"${list}_stage" > "$work.log" 2>&1 || { cat "$work.log"; echo "run.sh: the $list stage failed" >&2; exit 1; }
echo "golden $list: stage ran in $(( $(date +%s) - start )) s"
outputs=()
while IFS= read -r f; do
  [[ $inputs == *" $f "* ]] || outputs+=("$f")
done < <(find . -type f -printf '%P\n' | LC_ALL=C sort)
"$py" "$here/canon.py" digest "$work" "${outputs[@]}" > "$new"
[ -z "$keep" ] || { mkdir -p "$keep"; cp -r "$work/." "$keep/"; cp "$new" "$keep/digests.new"; }

if [ "$mode" = update ]; then
  {
    echo "# Golden digests ($list): canon.py digest of each output of stages.sh ${list}_stage,"
    echo "# one line per HDF5 object / JSON key / text file: PATH[:OBJECT] sha256[:16]."
    echo "# Made by tests/golden/run.sh update $list (make golden-update GOLDEN=$list);"
    echo "# an update needs its reason in the commit message (tests/golden/README.md)."
    cat "$new"
  } > "$file"
  echo "golden $list: $(wc -l < "$new") digests written to ${file#"$here"/}"
  exit 0
fi

[ -f "$file" ] || { echo "run.sh: $file missing: make golden-update GOLDEN=$list" >&2; exit 1; }
if diff -q <(grep -v '^#' "$file") "$new" >/dev/null; then
  echo "golden $list: all $(wc -l < "$new") digests match"
  exit 0
fi
"$py" - "$file" "$new" <<'PY'
import sys
def load(p):
    return dict(l.rsplit(" ", 1) for l in open(p).read().splitlines() if l and not l.startswith("#"))
old, new = load(sys.argv[1]), load(sys.argv[2])
changed = [k for k in old if k in new and old[k] != new[k]]
gone = [k for k in old if k not in new]
added = [k for k in new if k not in old]
files = sorted({k.split(":")[0] for k in changed + gone + added})
print(f"golden: {len(changed)} outputs changed, {len(gone)} missing, {len(added)} new, in {len(files)} files:")
for tag, keys in (("changed", changed), ("missing", gone), ("new", added)):
    for k in keys[:40]: print(f"  {tag:8s} {k}")
    if len(keys) > 40: print(f"  ... {len(keys) - 40} more {tag}")
PY
echo "If this change is intended (tests/golden/README.md): make golden-update GOLDEN=$list and state"
echo "the reason in the commit message; tests/golden/compare.sh OLD NEW shows the values (run.sh --keep DIR)."
exit 1
