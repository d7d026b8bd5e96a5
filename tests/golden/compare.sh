#!/usr/bin/env bash
# Compare two output trees of the toolkit file by file (issue 13, "Proof"):
#   HDF5  h5diff, exact (no tolerance; NaN equals NaN), without /provenance (the chain: version,
#         argv, checksums, times, host) and /h5md/creator's attributes (the writer's git describe;
#         its name is compared apart); /parameters is compared as h5dump text with the trees'
#         own paths replaced by <OUT>;
#   JSON  equal as parsed values (int/float kept apart) after dropping every "provenance" key,
#         paths of the trees replaced;
#   other text (CSV, MD, XDMF, SVG, HTML) equal line by line after the same path replacement
#         (none of them carries provenance lines; mktemp folder names that gnuplot writes into
#         the SVGs' <title>s are replaced, base64 SVGs in report.html decoded first); binary
#         files (PNG) byte-equal; provenance.json (the study's whole chain) is skipped.
# Prints a table (file, status, first difference); exit 0 when every file is the same, 1 when
# any differs or is missing from one tree, 2 on usage.
# usage: compare.sh [--allow REGEX]... [--old-root DIR] [--new-root DIR] OLD_DIR NEW_DIR
#   --allow REGEX   files whose relative path matches (bash =~) may differ: reported as
#                   "differs (allowed)", not a failure (e.g. the DEM's round-off exception)
#   --old-root/--new-root   the folder the tree was written in, when it was moved since
#                   (default: OLD_DIR and NEW_DIR themselves)
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3; [ -x "$py" ] || py=python3
canon="$py $here/canon.py"
usage() { echo "usage: compare.sh [--allow REGEX]... [--old-root DIR] [--new-root DIR] OLD_DIR NEW_DIR" >&2; exit 2; }
allow=() old_roots=() new_roots=()
while [ $# -gt 0 ]; do
  case $1 in
    --allow) [ $# -ge 2 ] || usage; allow+=("$2"); shift 2 ;;
    --old-root) [ $# -ge 2 ] || usage; old_roots+=("$2"); shift 2 ;;
    --new-root) [ $# -ge 2 ] || usage; new_roots+=("$2"); shift 2 ;;
    -h|--help) sed -n '2,/^set /p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) usage ;;
    *) break ;;
  esac
done
[ $# -eq 2 ] || usage
old=${1%/} new=${2%/}
for d in "$old" "$new"; do [ -d "$d" ] || { echo "compare.sh: $d: not a folder" >&2; exit 2; }; done
command -v h5diff >/dev/null && command -v h5dump >/dev/null || { echo "compare.sh: h5diff/h5dump missing (hdf5-tools)" >&2; exit 2; }
[ ${#old_roots[@]} -gt 0 ] || old_roots=("$old")
[ ${#new_roots[@]} -gt 0 ] || new_roots=("$new")
root_args=(); for r in "${old_roots[@]}"; do root_args+=(--old-root "$r"); done
for r in "${new_roots[@]}"; do root_args+=(--new-root "$r"); done
# h5dump text of one group of an HDF5 file (empty if the file has none), paths replaced
h5group() {  # FILE GROUP ROOT-ARGS...
  local f=$1 g=$2; shift 2
  h5dump -m %.17g -g "$g" "$f" 2>/dev/null | tail -n +2 | grep -v STRSIZE | "$py" -c '
import sys, os
roots = sorted({r for a in sys.argv[1:] for r in (a.rstrip("/"), os.path.realpath(a))}, key=len, reverse=True)
t = sys.stdin.read()
for r in roots: t = t.replace(r, "<OUT>")
sys.stdout.write(t)' "$@"
}

h5compare() {  # OLD NEW -> prints the first difference, returns 1 when different
  local a=$1 b=$2 out rc ra rb
  out=$(h5diff --exclude-path /provenance --exclude-path /parameters --exclude-attribute /h5md/creator "$a" "$b" 2>&1); rc=$?
  if [ $rc -ne 0 ]; then
    local hdr obj n vals
    hdr=$(echo "$out" | grep -m1 -e '^dataset:' -e '^attribute:' -e '^group' || true)
    if [ -n "$hdr" ]; then  # the object, its count of differences and the first one's values
      n=$(echo "$out" | grep -A1 -F -x "$hdr" | sed -n 2p)
      case $hdr in
        attribute:*) obj=$(echo "$hdr" | sed 's/^attribute: <[^ ]* of <\([^>]*\)>>.*/\1/')
                     n="@$(echo "$hdr" | sed 's/^attribute: <\([^ ]*\) of <.*/\1/'): $n" ;;
        *) obj=$(echo "$hdr" | sed 's/^[a-z]* *: <\([^>]*\)>.*/\1/'); n=": $n" ;;
      esac
      vals=$(h5diff -v "$a" "$b" "$obj" 2>/dev/null | awk -v h="$hdr" '$0 == h {f = 1; next}
             f && /^\[/ {$1 = $1; print; exit} f && /differences found/ {exit}')
      echo "$obj$n${vals:+; first (position old new diff): $vals}" | cut -c1-160
    elif [ -n "$out" ]; then
      echo "$out" | head -1 | cut -c1-140
    else  # an object or an attribute in one file only: h5diff counts it but says nothing; its
          # -v2 listing marks the files holding each object (and attribute) with an x per column
      h5diff -v2 --exclude-path /provenance --exclude-path /parameters --exclude-attribute /h5md/creator "$a" "$b" 2>&1 | awk '
        function side(l) { return index(l, "x") < 9 ? "old" : "new" }
        /^-+$/ && !top_done { top = 1; next }
        top && /^$/ { top = 0; top_done = 1; next }
        top && NF == 2 { print "only in " side($0) ": " $2; exit }
        /^(group|dataset) *: </ { obj = $0; sub(/^[^<]*</, "", obj); sub(/>.*$/, "", obj); next }
        /^ *-+$/ && top_done { attrs = 1; next }
        attrs && NF == 2 && $1 == "x" { name = $2; where = side($0) }
        /^Attributes status:/ { attrs = 0; if ($0 !~ / 0 only in obj1, 0 only in obj2/) { print obj "@" name ": attribute only in " where; exit } }'
    fi
    return 1
  fi
  ra=$(h5dump -a /h5md/creator/name "$a" 2>/dev/null | grep '(0)'); rb=$(h5dump -a /h5md/creator/name "$b" 2>/dev/null | grep '(0)')
  [ "$ra" = "$rb" ] || { echo "/h5md/creator@name: ${ra#*: } vs ${rb#*: }"; return 1; }
  local pa pb
  pa=$(h5group "$a" /parameters "${old_roots[@]}")
  pb=$(h5group "$b" /parameters "${new_roots[@]}")
  if [ "$pa" != "$pb" ]; then
    "$py" - <(echo "$pa") <(echo "$pb") <<'PY'
import sys, re
a, b = open(sys.argv[1]).read().splitlines(), open(sys.argv[2]).read().splitlines()
for x, y in zip(a, b):
    if x != y:
        # the parameters are one JSON string: show the first differing key
        ka = dict(re.findall(r'"([^"]+)":([^,{}]*)', x)); kb = dict(re.findall(r'"([^"]+)":([^,{}]*)', y))
        diff = [k for k in ka if ka.get(k) != kb.get(k)] + [k for k in kb if k not in ka]
        print("/parameters: " + (f'"{diff[0]}": {ka.get(diff[0])} vs {kb.get(diff[0])}' if diff else x.strip()[:60]))
        break
else:
    print(f"/parameters: {len(a)} lines vs {len(b)}")
PY
    return 1
  fi
  return 0
}

compare_one() {  # REL -> prints the first difference, returns 1 when different
  local rel=$1 a="$old/$1" b="$new/$1"
  case $rel in
    *.h5) h5compare "$a" "$b" ;;
    *.json) $canon json-diff "$a" "$b" "${root_args[@]}" ;;
    *.png|*.pdf|*.gz) cmp -s "$a" "$b" || { cmp "$a" "$b" 2>&1 | head -1 | sed "s|^.* differ: ||"; return 1; } ;;
    *) $canon text-diff "$a" "$b" "${root_args[@]}" ;;
  esac
}

allowed() { local r; for r in "${allow[@]}"; do [[ $1 =~ $r ]] && return 0; done; return 1; }

files=$( { (cd "$old" && find . -type f -printf '%P\n'); (cd "$new" && find . -type f -printf '%P\n'); } | LC_ALL=C sort -u)
n_same=0 n_diff=0 n_allowed=0 n_missing=0 n_skipped=0
printf '| %s | %s | %s |\n|---|---|---|\n' file status "first difference"
while IFS= read -r rel; do
  [ -n "$rel" ] || continue
  if [ ! -f "$old/$rel" ] || [ ! -f "$new/$rel" ]; then
    where=$([ -f "$old/$rel" ] && echo "missing in new" || echo "missing in old")
    if allowed "$rel"; then n_allowed=$((n_allowed + 1)); printf '| %s | %s (allowed) | |\n' "$rel" "$where"
    else n_missing=$((n_missing + 1)); printf '| %s | %s | |\n' "$rel" "$where"; fi
    continue
  fi
  if [ "${rel##*/}" = provenance.json ]; then  # study-report's copy of the whole chain
    n_skipped=$((n_skipped + 1)); printf '| %s | skipped (provenance only) | |\n' "$rel"; continue
  fi
  if first=$(compare_one "$rel"); then
    n_same=$((n_same + 1)); printf '| %s | same | |\n' "$rel"; continue
  fi
  first=${first//|/\\|}
  if allowed "$rel"; then n_allowed=$((n_allowed + 1)); printf '| %s | differs (allowed) | %s |\n' "$rel" "$first"
  else n_diff=$((n_diff + 1)); printf '| %s | DIFFERS | %s |\n' "$rel" "$first"; fi
done <<<"$files"
echo
echo "compare.sh: $n_same same, $n_diff differ, $n_missing missing, $n_allowed allowed to differ, $n_skipped provenance only ($old vs $new)"
[ $((n_diff + n_missing)) -eq 0 ]
