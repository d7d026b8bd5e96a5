#!/bin/bash
# The house rules, checked: every #include "room/..." in libcore/<room>/ must name a room that
# rooms.txt allows for it; every room of libcore must have a rule (a new room states its place);
# a tool includes libcore rooms and files of its own folder only, never another tool's.
# usage: check_rooms.sh SOURCE_DIR
set -euo pipefail
SRC=${1:?usage: check_rooms.sh SOURCE_DIR}
RULES="$(dirname "$0")/rooms.txt"
declare -A allowed
while read -r room rest; do
  [[ -z "$room" || "$room" == \#* ]] && continue
  allowed[$room]=" ${rest//-/} "
done < "$RULES"
rooms=()
for d in "$SRC"/libcore/*/; do rooms+=("$(basename "$d")"); done
is_room() { local r; for r in "${rooms[@]}"; do [ "$r" = "$1" ] && return 0; done; return 1; }
bad=0
for room in "${rooms[@]}"; do
  if [ -z "${allowed[$room]+x}" ]; then
    echo "libcore/$room: a room without a rule in rooms.txt (say what it may include)"; bad=1; continue
  fi
  while IFS=: read -r file line inc; do
    target=${inc%%/*}
    [ "$target" = "$room" ] && continue
    is_room "$target" || continue   # a third-party header such as "hwy/highway.h"
    case "${allowed[$room]}" in
      *" $target "*) ;;
      *) echo "${file#"$SRC"/}:$line: libcore/$room may not include \"$inc\" (rooms.txt: ${allowed[$room]})"; bad=1 ;;
    esac
  done < <(grep -rnoE '^[[:space:]]*#[[:space:]]*include[[:space:]]+"[^"]+"' "$SRC/libcore/$room" |
           sed -E 's/^([^:]+):([0-9]+):.*"([^"]+)"$/\1:\2:\3/')
done
for tool in "$SRC"/tools/*/; do
  while IFS=: read -r file line inc; do
    first=${inc%%/*}
    if [[ "$inc" == */* ]]; then
      is_room "$first" && continue
      [[ "$inc" == hwy/* || "$inc" == CLI/* || "$inc" == nlohmann/* ]] && continue
      echo "${file#"$SRC"/}:$line: a tool includes \"$inc\", which is no room of libcore"; bad=1
    else
      [ -f "$(dirname "$file")/$inc" ] || { echo "${file#"$SRC"/}:$line: \"$inc\" is not a file of this tool's folder"; bad=1; }
    fi
    [[ "$inc" == ../* || "$inc" == *tools/* ]] && { echo "${file#"$SRC"/}:$line: a tool includes another tool's file \"$inc\""; bad=1; }
  done < <(grep -rnoE '^[[:space:]]*#[[:space:]]*include[[:space:]]+"[^"]+"' "$tool" |
           sed -E 's/^([^:]+):([0-9]+):.*"([^"]+)"$/\1:\2:\3/')
done
if grep -rnE '#[[:space:]]*include[[:space:]]+"[^"]*tools/' "$SRC/libcore" >/dev/null; then
  grep -rnE '#[[:space:]]*include[[:space:]]+"[^"]*tools/' "$SRC/libcore" | sed 's/^/libcore includes a tool: /'; bad=1
fi
[ $bad -eq 0 ] && echo "PASS: ${#rooms[@]} rooms and $(ls -d "$SRC"/tools/*/ | wc -l) tools keep the house rules (rooms.txt)"
exit $bad
