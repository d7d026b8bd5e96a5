#!/usr/bin/env bash
# RUN prefix for the study benchmark: runs one recipe's command and appends
# "<stage> <wall s> <cpu s> <target>" to $STUDY_TIMES (stage = the tool's name).
set -u
stage=$(basename "$1")
target=$(printf '%s\n' "$@" | grep -A1 -x -e '-o' | tail -1)
t0=$(date +%s.%N)
/usr/bin/time -f "%U %S" -o "$STUDY_TIMES.$$" "$@"; rc=$?
t1=$(date +%s.%N)
# (the last line: a failed command's time output starts with "Command exited with non-zero status")
read -r u s < <(tail -n 1 "$STUDY_TIMES.$$"); rm -f "$STUDY_TIMES.$$"
echo "$stage $(echo "$t1 - $t0" | bc) $(echo "$u + $s" | bc) $target" >> "$STUDY_TIMES"
exit $rc
