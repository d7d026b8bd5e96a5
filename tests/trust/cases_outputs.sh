#!/usr/bin/env bash
# Outputs never destroy anything (issue "trust"): output = input refused, special files written
# through, several outputs all or none, leftovers, locks, signals, disk full, config.
# Usage: cases_outputs.sh BIN_DIR
source "$(dirname "$0")/lib.sh" "$1"

# The harness itself: a created or changed file under $T is a failed case.
( expect 0 '' -- touch "$T/stray" ) >"$H/self" 2>&1
check "harness: a file created under T fails the case" grep -q '^not ok .*stray' "$H/self"
rm -f "$T/stray"
echo x >"$T/keep"
( expect 0 '' -- sh -c "echo y >'$T/keep'" ) >"$H/self" 2>&1
check "harness: a changed file under T fails the case" grep -q '^not ok .*keep' "$H/self"
( expect 0 '' --creates "$T/new" -- touch "$T/new" ) >"$H/self" 2>&1
check "harness: --creates allows the named file" grep -q '^ok ' "$H/self"
rm -f "$T/new" "$T/keep"

t=$(fx_traj)
# usage errors write nothing
expect 2 'required' -- "$B/topo-voids" "$t"
expect 1 'No such file' -- "$B/topo-voids" "$T/missing.h5" -o "$T/v.h5"
# a success creates exactly its output
expect 0 '' --creates "$T/v.h5" -- "$B/topo-voids" -q "$t" -o "$T/v.h5"
