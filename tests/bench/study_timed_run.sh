#!/usr/bin/env bash
# RUN prefix for the study benchmark: runs one recipe's command and appends
# "<stage> <wall s> <cpu s> <target>" to $STUDY_TIMES (stage = the tool's name).
set -u
stage=$(basename "$1")
target=$(printf '%s\n' "$@" | grep -A1 -x -e '-o' | tail -1)
t0=$(date +%s.%N)
/usr/bin/time -f "%U %S" -o "$STUDY_TIMES.$$" "$@"; rc=$?
t1=$(date +%s.%N)
read -r u s < "$STUDY_TIMES.$$"; rm -f "$STUDY_TIMES.$$"
echo "$stage $(echo "$t1 - $t0" | bc) $(echo "$u + $s" | bc) $target" >> "$STUDY_TIMES"
exit $rc
