#!/bin/bash
# Kill-and-resume equality of biaxial-load: a run killed by SIGKILL (after a checkpoint) and then
# resumed, and a run stopped by SIGTERM and resumed, both end with the same bytes as an
# uninterrupted run (same arguments, SOURCE_DATE_EPOCH fixed so provenance times agree).
# usage: biaxial_resume.sh GEN_ASSEMBLY BIAXIAL_LOAD
set -euo pipefail
GEN=$1
BIAX=$2
export SOURCE_DATE_EPOCH=1700000000
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
mkdir -p "$W/ref" "$W/kill" "$W/term"
"$GEN" -q --preset loose -n 150 --kappa 1e3 --shrink-rate 1e-2 --seed 2 -o "$W/a.h5"
for d in ref kill term; do cp "$W/a.h5" "$W/$d/a.h5"; done
ARGS=(a.h5 -o out.h5 -I 2e-4 --eps-max 3 --eps-end 2 --snapshots-forward 0,1,2,3 --snapshots-reverse 2.5,2
      --series-every 200 --checkpoint-minutes 0.0005)
(cd "$W/ref" && "$BIAX" -q "${ARGS[@]}")
[ -f "$W/ref/out.h5" ] && [ -f "$W/ref/out.h5.xdmf" ] || { echo "FAIL: no output"; exit 1; }
[ ! -e "$W/ref/out.h5.ckpt" ] || { echo "FAIL: checkpoint left after a finished run"; exit 1; }

interrupt() {  # $1 = dir, $2 = signal
  cd "$W/$1"
  "$BIAX" -q "${ARGS[@]}" 2> err.txt &
  local pid=$!
  for _ in $(seq 1 2000); do [ -f out.h5.ckpt ] && break; sleep 0.005; done
  sleep 0.05
  kill -"$2" $pid 2>/dev/null || { echo "FAIL: run ended before it could be interrupted"; exit 1; }
  local rc=0
  wait $pid || rc=$?
  [ $rc -ne 0 ] || { echo "FAIL: interrupted run exited 0"; exit 1; }
  [ ! -e out.h5 ] || { echo "FAIL: output exists after interruption ($2)"; exit 1; }
  [ -f out.h5.ckpt ] || { echo "FAIL: no checkpoint after $2"; exit 1; }
  "$BIAX" "${ARGS[@]}" --resume 2> res.txt
  grep -q "resuming from out.h5.ckpt at step [1-9]" res.txt || { echo "FAIL: did not resume ($2)"; cat res.txt; exit 1; }
  cmp "$W/ref/out.h5" out.h5 || { echo "FAIL: resumed output differs after $2"; exit 1; }
  cmp "$W/ref/out.h5.xdmf" out.h5.xdmf || { echo "FAIL: xdmf differs after $2"; exit 1; }
  cd "$W"
}
interrupt kill KILL
interrupt term TERM
grep -q "interrupted by signal 15" "$W/term/err.txt" || { echo "FAIL: SIGTERM message missing"; cat "$W/term/err.txt"; exit 1; }
echo "PASS: kill/term + resume give identical bytes"
