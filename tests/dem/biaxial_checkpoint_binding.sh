#!/bin/bash
# A biaxial-load checkpoint resumes only the run it belongs to (issue: "Checkpoints resume only
# what they belong to"):
#  A. the issue's scenario: `biaxial-load a.h5 -o t.h5 --resume` interrupted, a.h5 regenerated as
#     another specimen, the same command rerun: refused (exit 2) naming the input, nothing
#     written, the checkpoint kept; --restart then gives the fresh run of the new specimen;
#  B. other options: refused naming the option; no flag at all with a checkpoint present: refused;
#  C. another toolkit version (a checkpoint re-sealed with another version string): refused;
#  D. single-bit flips at several offsets and a truncation: each refused (exit 1), nothing written.
# usage: biaxial_checkpoint_binding.sh GEN_ASSEMBLY BIAXIAL_LOAD
set -euo pipefail
GEN=$1
BIAX=$2
export SOURCE_DATE_EPOCH=1700000000
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"
fail() { echo "FAIL: $*"; exit 1; }
GARGS=(-q --preset loose -n 120 --kappa 1e3 --shrink-rate 1e-2)
COMMON=(-I 2e-4 --eps-end 2 --snapshots-forward 0,1,2,3 --snapshots-reverse 2.5,2 --series-every 200
        --checkpoint-minutes 0.0005)
ARGS=("${COMMON[@]}" --eps-max 3)
ARGS4=("${COMMON[@]}" --eps-max 4)
"$GEN" "${GARGS[@]}" --seed 2 -o a.h5

# run "$@" expecting exit code $1 and stderr matching $2; t.h5 must not appear
expect() {
  local code=$1 re=$2 rc=0
  shift 2
  "$@" 2> err.txt || rc=$?
  [ $rc -eq "$code" ] || { cat err.txt; fail "'$*' exit $rc, expected $code"; }
  grep -Eq -- "$re" err.txt || { cat err.txt; fail "'$*' message does not match /$re/"; }
  [ ! -e t.h5 ] || fail "'$*' wrote t.h5"
}

# start the run and stop it with SIGTERM once a checkpoint exists
interrupted_run() {
  "$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}" --resume 2> /dev/null &
  local pid=$! rc=0
  for _ in $(seq 1 2000); do [ -f t.h5.ckpt ] && break; sleep 0.005; done
  sleep 0.05
  kill -TERM $pid 2>/dev/null || fail "run ended before it could be interrupted"
  wait $pid || rc=$?
  [ $rc -eq 1 ] || fail "interrupted run exit $rc, expected 1"
  [ -f t.h5.ckpt ] && [ ! -e t.h5 ] || fail "interruption left no checkpoint or an output"
}

# ---- A. the issue's scenario
interrupted_run
cp t.h5.ckpt saved.ckpt
"$GEN" "${GARGS[@]}" --seed 3 -o a.h5   # another specimen under the same name
expect 2 "t.h5.ckpt: checkpoint belongs to another run, not resumed: the input a.h5 is not the one it was started from \(SHA-256 [0-9a-f]{12}\.\.\. then, [0-9a-f]{12}\.\.\. now\) \(--restart discards it" \
  "$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}" --resume
cmp -s t.h5.ckpt saved.ckpt || fail "a refused resume changed the checkpoint"
"$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}" --restart || fail "--restart failed"
[ ! -e t.h5.ckpt ] || fail "checkpoint left after the finished --restart run"
mkdir fresh && cp a.h5 fresh/ && (cd fresh && "$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}")
h5diff --exclude-path /provenance t.h5 fresh/t.h5 || fail "--restart output differs from a fresh run of the new specimen"
h5dump -d /parameters/biaxial-load t.h5 > /dev/null  # readable
rm t.h5
echo "ok A: resume against a regenerated input refused (exit 2), --restart = fresh run"

# ---- B. other options; a checkpoint present and no flag
interrupted_run
cp t.h5.ckpt saved.ckpt
expect 2 "checkpoint belongs to another run.*--eps-max is 4, the checkpoint's 3" \
  "$BIAX" -q a.h5 -o t.h5 "${ARGS4[@]}" --resume
OTHER=("${ARGS[@]}" --mu 0.3)
expect 2 "--mu is 0.3, the checkpoint's 0.5" "$BIAX" -q a.h5 -o t.h5 "${OTHER[@]}" --resume
expect 2 "t.h5.ckpt: a checkpoint of an interrupted run exists: --resume continues it, --restart discards it" \
  "$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}"
expect 2 "excludes" "$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}" --resume --restart
cmp -s t.h5.ckpt saved.ckpt || fail "a refused run changed the checkpoint"
echo "ok B: other options and a missing --resume/--restart refused, checkpoint kept"

# ---- C. another toolkit version: re-seal the checkpoint with another version string
python3 - t.h5.ckpt other.ckpt <<'EOF'
import hashlib, json, struct, sys
b = open(sys.argv[1], 'rb').read()
n = struct.unpack('<Q', b[8:16])[0]
body = b[16:16 + n]
k = struct.unpack('<Q', body[:8])[0]
bind = json.loads(body[8:8 + k])
bind['version'] = 'v0.0-other'
nb = json.dumps(bind, separators=(',', ':')).encode()
body = struct.pack('<Q', len(nb)) + nb + body[8 + k:]
head = b[:8] + struct.pack('<Q', len(body)) + body
open(sys.argv[2], 'wb').write(head + hashlib.sha256(head).digest())
EOF
cp other.ckpt t.h5.ckpt
expect 2 "it was written by biaxial-load v0.0-other, this is " "$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}" --resume
cp saved.ckpt t.h5.ckpt
echo "ok C: a checkpoint of another version refused"

# ---- D. corrupted checkpoints: single-bit flips at several offsets, a truncation
size=$(stat -c %s saved.ckpt)
for off in 0 7 9 16 40 200 $((size / 3)) $((size / 2)) $((size - 40)) $((size - 1)); do
  python3 -c "
import sys
b = bytearray(open('saved.ckpt', 'rb').read()); b[$off] ^= 0x10
open('t.h5.ckpt', 'wb').write(b)"
  cp t.h5.ckpt flipped.ckpt
  expect 1 "t.h5.ckpt: (not a biaxial-load checkpoint|checkpoint of another format version|checkpoint corrupt)" \
    "$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}" --resume
  cmp -s t.h5.ckpt flipped.ckpt || fail "a refused resume changed the corrupt checkpoint (offset $off)"
done
head -c $((size - 100)) saved.ckpt > t.h5.ckpt
expect 1 "t.h5.ckpt: checkpoint corrupt or truncated" "$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}" --resume
echo "ok D: 10 single-bit flips (offsets 0 .. $((size - 1)) of $size) and a truncation refused (exit 1)"
# the intact checkpoint still resumes to the uninterrupted result
cp saved.ckpt t.h5.ckpt
"$BIAX" a.h5 -o t.h5 "${ARGS[@]}" --resume 2> res.txt
grep -q "resuming from t.h5.ckpt at step [1-9]" res.txt || { cat res.txt; fail "intact checkpoint did not resume"; }
mkdir ref && cp a.h5 ref/ && (cd ref && "$BIAX" -q a.h5 -o t.h5 "${ARGS[@]}" --resume)  # same argv as the interrupted run
cmp t.h5 ref/t.h5 || fail "resumed output differs from the uninterrupted run"
echo "PASS"
