#!/usr/bin/env bash
# Bad inputs are errors, never signals or silent results (issue "trust"): NaN/inf/huge option
# values, seeds, frame ranges, guards on short runs, checkpoints of another run or corrupt,
# foreign/truncated/corrupt input files, NaN fields, H5MD versions, nearly coincident disks,
# missing and read-only directories. Every case asserts exit code, message and that nothing under
# $T was created or changed (lib.sh).
# Usage: cases_inputs.sh BIN_DIR
source "$(dirname "$0")/lib.sh" "$1"

a=$(fx_assembly)
s=$(fx_samples)
m=$(fx_micro)
t=$(fx_traj)
SHORT=(-I 1e-2 --eps-max 1 --eps-end 0.5 --snapshots-forward 0,0.5,1 --snapshots-reverse 0.75)

# ---- numeric options: NaN, inf, huge values are usage errors with plain, readable messages
expect 2 '^gen-assembly: --d-large: must be a finite number in \[0\.001, 1000\], got inf$' \
  -- "$B/gen-assembly" -q -n 50 --d-large inf -o "$T/g.h5"
expect 2 '^gen-assembly: --d-small: must be a finite number in \[0\.001, 1000\], got inf$' \
  -- "$B/gen-assembly" -q -n 50 --d-small inf -o "$T/g.h5"
expect 2 '^gen-assembly: --d-large: must be a finite number in \[0\.001, 1000\], got nan$' \
  -- "$B/gen-assembly" -q -n 50 --d-large nan -o "$T/g.h5"
expect 2 '^gen-assembly: --d-large: must be a finite number in \[0\.001, 1000\], got 1e\+300$' \
  -- "$B/gen-assembly" -q -n 50 --d-large 1e300 -o "$T/g.h5"
expect 2 '^gen-assembly: --d-large / --d-small = 500 is not in \[0\.01, 100\]$' \
  -- "$B/gen-assembly" -q -n 50 --d-small 0.002 --d-large 1 -o "$T/g.h5"
# a range message prints numbers with %g, not 300 digits
expect 2 '^biaxial-load: --eps-max: must be a finite number in \[0\.001, 90\], got 1\.5e\+308$' \
  -- "$B/biaxial-load" -q "$a" -o "$T/t.h5" --eps-max 1.5e308
expect 2 '^entropy-estimate: --level: must be a finite number in \[0\.5, 0\.999\], got nan$' \
  -- "$B/entropy-estimate" -q --samples "$s" --level nan -o "$T/e.json"
expect 2 '^stationarity-test: --level: must be a finite number in \[0\.5, 0\.9999\], got nan$' \
  -- "$B/stationarity-test" -q --dense "$t" "${STAT_WINDOWS[@]}" --level nan -o "$T/st.json"
expect 2 '^draw-assembly: --width: must be a finite number in \[1, 100000\], got inf$' \
  -- "$B/draw-assembly" "$a" -o "$T/a.svg" --width inf
expect 2 '^entropy-estimate: --dequantise: must be a finite number in \(0, 1e\+06\], got nan$' \
  -- "$B/entropy-estimate" -q --samples "$s" --dequantise nan -o "$T/e.json"
expect 2 "^gen-assembly: --count-small: must be an integer in \[0, 100000000\] \(decimal, no leading zero\), got '010'$" \
  -- "$B/gen-assembly" -q --count-small 010 --count-large 20 -o "$T/g.h5"

# ---- seeds: no wrap-around, no oversized seed recorded inconsistently
expect 2 '^gen-assembly: --seed: must be an integer in \[0, 9223372036854775807\], got -1$' \
  -- "$B/gen-assembly" -q -n 50 --seed -1 -o "$T/g.h5"
expect 2 '^gen-assembly: --seed: must be an integer in \[0, 9223372036854775807\], got 18446744073709551616$' \
  -- "$B/gen-assembly" -q -n 50 --seed 18446744073709551616 -o "$T/g.h5"
expect 2 '^entropy-estimate: --seed: must be an integer in \[0, 9223372036854775807\], got -1$' \
  -- "$B/entropy-estimate" -q --samples "$s" --seed -1 -o "$T/e.json"

# ---- snapshot lists: plain messages, no "internal: trajectory without frames", no stray .ckpt
expect 2 '^biaxial-load: --snapshots-forward: must be a finite number in \[0, 90\], got nan$' \
  -- "$B/biaxial-load" -q "$a" -o "$T/t.h5" --snapshots-forward nan
expect 2 '^biaxial-load: --snapshots-forward: 5 lies beyond --eps-max 3 \(never reached\)$' \
  -- "$B/biaxial-load" -q "$a" -o "$T/t.h5" --eps-max 3 --snapshots-forward 0,5
# ---- the rate schedule: both halves or neither
expect 2 '^biaxial-load: --slow-inertial-number and --slow-strain go together \(a rate schedule needs both > 0\)$' \
  -- "$B/biaxial-load" -q "$a" -o "$T/t.h5" --slow-inertial-number 1e-4
expect 2 '^biaxial-load: --slow-inertial-number: 1e-09 is below 1e-7 \(the range of -I\)$' \
  -- "$B/biaxial-load" -q "$a" -o "$T/t.h5" --slow-inertial-number 1e-9 --slow-strain 0.2
expect 2 '^entropy-estimate: --snapshots: range 5-2 runs backwards \(write the smaller index first\)$' \
  -- "$B/entropy-estimate" -q --study "$m" --snapshots 5-2 -o "$T/e.json"
expect 2 '^entropy-estimate: --snapshots: frame 99 does not exist \(frames 0\.\.3\)$' \
  -- "$B/entropy-estimate" -q --study "$m" --snapshots 0,99 -o "$T/e.json"

# ---- guards on every run, however short (the issue's 57-step run at I = 1 exited 0)
expect 1 '^biaxial-load: .*a\.h5: loading stopped: step [0-9]+, eps11 = .*: servo runaway: \|p/p0 - 1\| = .* > 0\.5$' \
  -- "$B/biaxial-load" -q "$a" -o "$T/t.h5" -I 1 --eps-max 3 --eps-end 2.5

# ---- checkpoints of another run, corrupt, or forgotten --resume: refused, checkpoint untouched
mkdir -p "$T/ck"
cp "$a" "$T/ck/a.h5"
ck_args=(-q a.h5 -o t.h5 -I 2e-4 --eps-max 3 --eps-end 2 --snapshots-forward 0,3 --snapshots-reverse 2
         --checkpoint-minutes 0.0005 --resume)
(cd "$T/ck" || exit 1
 "$B/biaxial-load" "${ck_args[@]}" 2>/dev/null &
 pid=$!
 for _ in $(seq 1 2000); do [ -f t.h5.ckpt ] && break; sleep 0.005; done
 sleep 0.05; kill -TERM $pid; wait $pid) || true
if [ -f "$T/ck/t.h5.ckpt" ] && [ ! -e "$T/ck/t.h5" ]; then
  "$B/gen-assembly" -q -n 60 --seed 4 -o "$T/ck/b.h5"   # another specimen
  cp "$T/ck/t.h5.ckpt" "$T/good.ckpt"
  cp "$T/ck/b.h5" "$T/ck/a.h5"                          # regenerated under the same name
  expect 2 '^biaxial-load: t\.h5\.ckpt: checkpoint belongs to another run, not resumed: the input a\.h5 is not the one it was started from' \
    -- sh -c "cd '$T/ck' && exec '$B/biaxial-load' ${ck_args[*]}"
  cp "$T/fx/a.h5" "$T/ck/a.h5"
  expect 2 "biaxial-load: t\.h5\.ckpt: checkpoint belongs to another run, not resumed: --mu is 0\.7, the checkpoint's 0\.5" \
    -- sh -c "cd '$T/ck' && exec '$B/biaxial-load' ${ck_args[*]} --mu 0.7"
  expect 2 '^biaxial-load: t\.h5\.ckpt: a checkpoint of an interrupted run exists: --resume continues it, --restart discards it$' \
    -- sh -c "cd '$T/ck' && exec '$B/biaxial-load' ${ck_args[*]/--resume/}"
  python3 -c "
b = bytearray(open('$T/good.ckpt', 'rb').read()); b[len(b) // 2] ^= 4
open('$T/ck/t.h5.ckpt', 'wb').write(b)"
  expect 1 '^biaxial-load: t\.h5\.ckpt: checkpoint corrupt: its SHA-256 checksum does not match its contents$' \
    -- sh -c "cd '$T/ck' && exec '$B/biaxial-load' ${ck_args[*]}"
  cp "$T/fx/s.txt" "$T/ck/t.h5.ckpt"
  expect 1 '^biaxial-load: t\.h5\.ckpt: not a biaxial-load checkpoint$' \
    -- sh -c "cd '$T/ck' && exec '$B/biaxial-load' ${ck_args[*]}"
else
  skip "checkpoint cases" "the run could not be interrupted after its first checkpoint"
fi
rm -rf "$T/ck" "$T/good.ckpt"

# ---- truncated, foreign and corrupt input files
head -c 3000 "$a" >"$T/trunc.h5"
expect 1 '^biaxial-load: .*trunc\.h5: ' -- "$B/biaxial-load" -q "$T/trunc.h5" -o "$T/t.h5"
e=$(fx_entropy)
expect 1 '^biaxial-load: .*e\.json: not an HDF5 file' -- "$B/biaxial-load" -q "$e" -o "$T/t.h5"
expect 1 '^topo-voids: .*e\.json: not an HDF5 file' -- "$B/topo-voids" -q "$e" -o "$T/v.h5"
expect 1 '^extract-micro: .*s\.txt: not an HDF5 file' -- "$B/extract-micro" -q "$T/fx/s.txt" "$(fx_voids)" -o "$T/m.h5"
expect 1 'No such file' -- "$B/biaxial-load" -q "$T/missing.h5" -o "$T/t.h5"
printf 'LAMMPS data file\n\n60 atoms\n1 atom types\n' >"$T/short.data"
expect 1 '^biaxial-load: .*short\.data: ' -- "$B/biaxial-load" -q "$T/short.data" -o "$T/t.h5"

# ---- NaN fields, H5MD versions, nearly coincident disks (files edited with h5py)
PY=""
for p in python3 /usr/bin/python3; do "$p" -c 'import h5py' 2>/dev/null && { PY=$p; break; }; done
edit() {  # edit SRC DST PYTHON-STATEMENTS (f = the opened copy)
  cp "$1" "$2" && "$PY" -c "import h5py, numpy as np
f = h5py.File('$2', 'r+')
$3
f.close()"
}
if [ -n "$PY" ]; then
  edit "$a" "$T/nan_r.h5" "r = f['/particles/all/radius']; v = r[...]; v[3] = np.nan; r[...] = v"
  expect 1 '^biaxial-load: .*nan_r\.h5: particle 3 has a non-positive or non-finite radius$' \
    -- "$B/biaxial-load" -q "$T/nan_r.h5" -o "$T/t.h5"
  edit "$a" "$T/nan_x.h5" "x = f['/particles/all/position/value']; v = x[...]; v[-1, 5, 1] = np.inf; x[...] = v"
  expect 1 '^biaxial-load: .*nan_x\.h5: frame 0: particle 5 has a non-finite position$' \
    -- "$B/biaxial-load" -q "$T/nan_x.h5" -o "$T/t.h5"
  edit "$t" "$T/h5md2.h5" "f['/h5md'].attrs['version'] = np.array([2, 0], dtype=np.int32)"
  expect 1 '^topo-voids: .*h5md2\.h5: H5MD version 2\.0 is not supported \(this reader understands H5MD 1\.x\)$' \
    -- "$B/topo-voids" -q "$T/h5md2.h5" -o "$T/v.h5"
  edit "$a" "$T/near.h5" "x = f['/particles/all/position/value']; r = f['/particles/all/radius'][...]
v = x[...]; v[-1, 1] = v[-1, 0] + [0.02 * r[0], 0]; x[...] = v"
  expect 0 '^biaxial-load: warning: .*near\.h5: [0-9]+ pair\(s\) of disks overlap by more than --max-overlap 0\.25 of the smaller radius, the deepest by [0-9.]+ \(near 2 or more: nearly coincident disks\)' \
    --creates "$T/t.h5" --creates "$T/t.h5.xdmf" --creates "$T/t.h5.strain.xdmf" -- "$B/biaxial-load" -q "$T/near.h5" -o "$T/t.h5" "${SHORT[@]}"
  rm -f "$T/t.h5" "$T/t.h5.xdmf" "$T/t.h5.strain.xdmf"
  edit "$a" "$T/same.h5" "x = f['/particles/all/position/value']; v = x[...]; v[-1, 1] = v[-1, 0]; x[...] = v"
  expect 1 '^biaxial-load: .*same\.h5: two disks have the same centre \(no contact normal between them\)$' \
    -- "$B/biaxial-load" -q "$T/same.h5" -o "$T/t.h5"
else
  skip "NaN fields, H5MD version, nearly coincident disks" "no python3 with h5py (scripts/deps.sh test)"
fi

# ---- missing and read-only output directories
expect 1 '^gen-assembly: .*nodir/g\.h5: ' -- "$B/gen-assembly" -q -n 50 -o "$T/nodir/g.h5"
expect 1 '^biaxial-load: .*nodir/t\.h5(\.ckpt)?: ' -- "$B/biaxial-load" -q "$a" -o "$T/nodir/t.h5" "${SHORT[@]}"
mkdir -p "$T/ro"
if mount -t tmpfs -o ro,size=1m tmpfs "$T/ro" 2>/dev/null; then
  on_exit "umount '$T/ro'"
  expect 1 '^gen-assembly: .*ro/g\.h5: ' -- "$B/gen-assembly" -q -n 50 -o "$T/ro/g.h5"
  expect 1 '^topo-voids: .*ro/v\.h5: ' -- "$B/topo-voids" -q "$t" -o "$T/ro/v.h5"
elif [ "$(id -u)" -ne 0 ]; then
  chmod a-w "$T/ro"
  expect 1 '^gen-assembly: .*ro/g\.h5: ' -- "$B/gen-assembly" -q -n 50 -o "$T/ro/g.h5"
  chmod u+w "$T/ro"
else
  skip "read-only directory" "root cannot mount a read-only tmpfs here and ignores permissions"
fi

# ---- the largest seed accepted is recorded exactly (options, provenance record, parameters)
check "gen-assembly --seed 9223372036854775807 recorded exactly 3 times" sh -c "
  '$B/gen-assembly' -q -n 30 --preset loose --seed 9223372036854775807 -o '$T/big.h5' &&
  n=\$( (h5dump -d /provenance '$T/big.h5'; h5dump -d /parameters/gen-assembly '$T/big.h5') |
        grep -o '\"seed\":9223372036854775807' | wc -l) && rm -f '$T/big.h5' && [ \"\$n\" -eq 3 ]"
