#!/bin/bash
# SIGKILL/SIGTERM storm: one short biaxial-load run (checkpoints every ~30 ms with
# --checkpoint-minutes 0.0005) killed KILLS times at random moments (alternately SIGKILL and
# SIGTERM, delays drawn from a seeded RANDOM), resumed each time with --resume. Every rerun's exit
# code is checked (killed: 137 for SIGKILL; 1 for a SIGTERM caught by the run loop or by the
# runner before it, 143 for one that came before any handler was installed at start-up; 0 if the run finished first), and the final output
# must equal the uninterrupted run byte for byte (cmp, and h5diff --exclude-path /provenance as
# the README compares runs).
# usage: biaxial_kill_storm.sh GEN_ASSEMBLY BIAXIAL_LOAD [KILLS]
set -euo pipefail
GEN=$1
BIAX=$2
KILLS=${3:-16}
export SOURCE_DATE_EPOCH=1700000000
W=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] || rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$W/ref" "$W/storm"
"$GEN" -q --preset loose -n 150 --kappa 1e3 --shrink-rate 1e-2 --seed 2 -o "$W/ref/a.h5"
cp "$W/ref/a.h5" "$W/storm/a.h5"
ARGS=(a.h5 -o out.h5 -I 2e-4 --eps-max 3 --eps-end 2 --snapshots-forward 0,1,2,3 --snapshots-reverse 2.5,2
      --series-every 200 --checkpoint-minutes 0.0005)
t0=$(date +%s%N)
(cd "$W/ref" && "$BIAX" -q "${ARGS[@]}" --resume)  # the same argv as the stormed runs (provenance)
ref_ms=$(( ($(date +%s%N) - t0) / 1000000 ))
cd "$W/storm"
RANDOM=20261217  # seeded: the same kill moments on every run of the test
# The storm needs at least 10 kills before the run ends. The machine's load can make the stormed
# runs much faster than the reference run that set the delays; if the run finishes first, the storm
# starts over from the assembly with delays half as long (at most three times).
for divisor in 8 16 32 64; do
rm -f out.h5 out.h5.ckpt out.h5.xdmf out.h5.strain.xdmf
kills=0 finished_early=0 attempt=0 resumed=0
while [ $kills -lt "$KILLS" ]; do
  attempt=$((attempt + 1))
  [ $attempt -le $((3 * KILLS)) ] || fail "no progress after $attempt attempts"
  sig=$([ $((attempt % 2)) -eq 1 ] && echo KILL || echo TERM)
  delay_ms=$((20 + RANDOM % (ref_ms / divisor + 1)))  # from start-up to a fraction of the run
  "$BIAX" -q "${ARGS[@]}" --resume 2> err.txt &
  pid=$!
  sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
  sent=1
  kill -"$sig" $pid 2>/dev/null || sent=0
  rc=0
  wait $pid 2>/dev/null || rc=$?
  if [ $rc -eq 0 ]; then  # the run finished before the signal: the output must be complete
    [ -f out.h5 ] && [ ! -e out.h5.ckpt ] || fail "exit 0 without a complete output"
    finished_early=1
    break
  fi
  case "$sig:$rc" in
    KILL:137) ;;
    # caught by the run loop ("...; checkpoint written") or by the runner before the loop began
    TERM:1) grep -q "interrupted by signal 15" err.txt || { cat err.txt; fail "SIGTERM exit 1 without its message"; } ;;
    TERM:143) ;;
    *) cat err.txt; fail "attempt $attempt: SIG$sig (sent=$sent) gave exit $rc" ;;
  esac
  [ ! -e out.h5 ] || fail "output exists after an interrupted run (SIG$sig, exit $rc)"
  kills=$((kills + 1))
  echo "kill $kills: SIG$sig after ${delay_ms} ms, exit $rc"
done
[ $kills -lt 10 ] || break
echo "the run finished after $kills kills (delays up to 1/$divisor of the reference run): storm again"
done
if [ $finished_early -eq 0 ]; then
  "$BIAX" "${ARGS[@]}" --resume 2> res.txt || { cat res.txt; fail "final resume failed"; }
  grep -q "resuming from out.h5.ckpt at step [1-9]" res.txt && resumed=1
fi
[ $kills -ge 10 ] || fail "only $kills kills landed before the run finished (need 10)"
[ $finished_early -eq 1 ] || [ $resumed -eq 1 ] || fail "the final run did not resume from a checkpoint"
[ ! -e out.h5.ckpt ] || fail "checkpoint left after the finished run"
cmp "$W/ref/out.h5" out.h5 || fail "stormed output differs from the uninterrupted run"
cmp "$W/ref/out.h5.xdmf" out.h5.xdmf || fail "xdmf differs"
h5diff --exclude-path /provenance "$W/ref/out.h5" out.h5 || fail "h5diff reports a difference"
echo "PASS: $kills kills at random moments (uninterrupted run ${ref_ms} ms), resumed each time; output identical"
