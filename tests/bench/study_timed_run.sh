#!/usr/bin/env bash
# RUN prefix for the study benchmark: runs one recipe's command and appends
# "<stage> <wall s> <cpu s> <target> <end, s since the epoch>" to $STUDY_TIMES (stage = the
# tool's name; the end time gives each stage's span in study_bench.sh).
# Bash's own `time` (user + system CPU of the command and its children) and awk: no packages
# beyond bash and coreutils, so the test suite's users of this prefix (study_finite_size_tiny)
# run on a bare machine.
set -u
stage=$(basename "$1")
target=$(printf '%s\n' "$@" | grep -A1 -x -e '-o' | tail -1)
tmp="$STUDY_TIMES.$$"
TIMEFORMAT='%R %U %S'
# the command's own stderr goes to fd 3 (the caller's stderr); only time's line goes to $tmp
{ time "$@" 2>&3 3>&-; } 3>&2 2>"$tmp"
rc=$?
read -r w u s < <(tail -n 1 "$tmp"); rm -f "$tmp"
awk -v st="$stage" -v w="${w:-0}" -v u="${u:-0}" -v s="${s:-0}" -v t="$target" -v e="$(date +%s.%N)" \
  'BEGIN { printf "%s %s %.3f %s %.3f\n", st, w, u + s, t, e }' >> "$STUDY_TIMES"
exit $rc
