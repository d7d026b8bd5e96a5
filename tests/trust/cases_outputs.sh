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

a=$(fx_assembly) v=$(fx_voids) m=$(fx_micro) s=$(fx_samples) st=$(fx_stationarity) e=$(fx_entropy)
SVG_OPTS=(--no-voids)

# ---- an output that is an input is refused (same file by device + inode, not by string)
expect 2 'is also the input' -- "$B/topo-voids" -q "$t" -o "$t"
expect 2 'is also the input' -m "topo-voids: output is the input by another spelling" -- "$B/topo-voids" -q "$t" -o "$T/fx/../fx/./t.h5"
ln -s fx/t.h5 "$T/t-link.h5"; ln "$t" "$T/t-hard.h5"
expect 2 'is also the input' -m "topo-voids: output is a symlink to the input" -- "$B/topo-voids" -q "$t" -o "$T/t-link.h5"
expect 2 'is also the input' -m "topo-voids: output is a hard link of the input" -- "$B/topo-voids" -q "$t" -o "$T/t-hard.h5"
rm -f "$T/t-link.h5" "$T/t-hard.h5"
expect 2 'is also the input' -- "$B/extract-micro" -q "$t" "$v" -o "$v"
expect 2 'is also the input' -- "$B/biaxial-load" -q "$a" -o "$a"
expect 2 'is also the input' -m "biaxial-load: sidecar .xdmf would overwrite the input" -- "$B/biaxial-load" -q "$t.xdmf" -o "$t"
expect 2 'is also the input' -- "$B/draw-assembly" -q "$t" -o "$t"
expect 2 'is also the input' -- "$B/draw-assembly" -q "$t" --voids "$v" -o "$T/p.svg" --png "$v"
expect 2 'is also the input' -- "$B/stationarity-test" -q --dense "$t" "${STAT_WINDOWS[@]}" -o "$t"
expect 2 'is also the input' -- "$B/entropy-estimate" -q --samples "$s" --estimators knn -o "$s"
expect 2 'is also the input' -- "$B/entropy-estimate" -q --samples "$s" --estimators knn --csv "$s"
mkdir "$T/rep"; cp "$e" "$T/rep/report.md"
expect 2 'is also the input' -m "study-report: report.md is an input" -- "$B/study-report" -q --dense "$t" --entropy "$T/rep/report.md" --out-dir "$T/rep"
rm -rf "$T/rep"
expect 2 'two outputs' -- "$B/gen-assembly" -q -n 50 -o "$T/x.h5" --lammps-data "$T/./x.h5"
expect 2 'two outputs' -- "$B/entropy-estimate" -q --samples "$s" --estimators knn -o - --csv -

# ---- special outputs: symlinks write their target, FIFOs are written through, '-' is stdout
mkdir "$T/real"; ln -s real/e.csv "$T/e-link.csv"
expect 0 '' --creates "$T/real/e.csv" --creates "$T/real/e.json" -m "entropy-estimate: --csv symlink writes its target" -- \
  "$B/entropy-estimate" -q --samples "$s" --estimators knn --bootstrap 0 -o "$T/real/e.json" --csv "$T/e-link.csv"
check "symlink output: still a symlink, target holds the CSV" bash -c "[ -L '$T/e-link.csv' ] && head -1 '$T/real/e.csv' | grep -q quantity"
rm -rf "$T/real" "$T/e-link.csv"
mkdir "$T/real"; ln -s real/v.h5 "$T/v-link.h5"
expect 0 '' --creates "$T/real/v.h5" -m "topo-voids: dangling symlink output creates its target" -- "$B/topo-voids" -q "$t" -o "$T/v-link.h5"
check "HDF5 through a symlink: link kept, target valid" bash -c "[ -L '$T/v-link.h5' ] && h5ls '$T/real/v.h5' >/dev/null"
rm -rf "$T/real" "$T/v-link.h5"
mkfifo "$T/pipe"
cat "$T/pipe" >"$H/got" & reader=$!
expect 0 '' -m "entropy-estimate: FIFO output written through" -- "$B/entropy-estimate" -q --samples "$s" --estimators knn --bootstrap 0 -o "$T/pipe"
wait $reader
check "FIFO output: still a FIFO, reader got the JSON" bash -c "[ -p '$T/pipe' ] && grep -q '\"schema\": \"entropy-estimate/' '$H/got'"
cat "$T/pipe" >"$H/got.h5" & reader=$!
expect 0 '' -m "topo-voids: HDF5 through a FIFO" -- "$B/topo-voids" -q "$t" -o "$T/pipe"
wait $reader
check "FIFO HDF5 output: reader got a valid voids file" bash -c "[ -p '$T/pipe' ] && h5ls '$H/got.h5/voids' >/dev/null"
rm -f "$T/pipe"
ln -s /proc/self/fd/1 "$T/stdout-link"  # what /dev/stdout is, inside T: a link to the pipe
expect 0 '' -m "entropy-estimate: --csv through a link to a pipe (like /dev/stdout) is written through" -- \
  bash -c "set -o pipefail; '$B/entropy-estimate' -q --samples '$s' --estimators knn --bootstrap 0 -o '$H/j.json' --csv '$T/stdout-link' | cat >'$H/piped'"
check "link to the pipe kept, the pipe got the CSV" bash -c "[ -L '$T/stdout-link' ] && head -1 '$H/piped' | grep -q quantity"
rm -f "$T/stdout-link"
expect 2 'standard output' -- "$B/topo-voids" -q "$t" -o -
expect 2 'standard output' -- "$B/gen-assembly" -q -n 50 -o -
expect 2 'standard output' -- "$B/extract-micro" -q "$t" "$v" -o -
expect 2 'standard output' -- "$B/biaxial-load" -q "$a" -o -
expect 0 '' -m "draw-assembly: -o - writes the SVG to stdout" -- "$B/draw-assembly" -q "$t" -o -
check "draw-assembly -o -: stdout is the SVG" grep -q '</svg>' "$OUT"

# ---- several outputs: all or none
mkdir -p "$H/fakebin"; printf '#!/bin/sh\nexit 1\n' >"$H/fakebin/rsvg-convert"; chmod +x "$H/fakebin/rsvg-convert"
expect 1 'PNG conversion failed' -m "draw-assembly: failed --png leaves no SVG either" -- \
  env PATH="$H/fakebin:$PATH" "$B/draw-assembly" -q "$t" -o "$T/p.svg" --png "$T/p.png"
if command -v rsvg-convert >/dev/null || command -v convert >/dev/null; then
  expect 0 '' --creates "$T/p.svg" --creates "$T/p.png" -- "$B/draw-assembly" -q "$t" -o "$T/p.svg" --png "$T/p.png"
  check "draw-assembly --png: a PNG" bash -c "head -c 8 '$T/p.png' | grep -q PNG"
  rm -f "$T/p.svg" "$T/p.png"
else
  skip "draw-assembly --png writes both" "no rsvg-convert or convert"
fi
mkdir "$T/t2.h5.xdmf"
expect 1 'is a directory' -m "biaxial-load: unwritable sidecar, no trajectory" -- "$B/biaxial-load" -q "$a" -o "$T/t2.h5" --eps-max 0.1 --no-reverse
rmdir "$T/t2.h5.xdmf"
expect 1 'No such file' -m "gen-assembly: --lammps-data in a missing folder refused before the run" -- \
  "$B/gen-assembly" -q -n 50 -o "$T/a2.h5" --lammps-data "$T/nodir/x.data"

# ---- leftovers of killed runs
sh -c 'exit 0' & dead=$!; wait $dead
echo half >"$T/v.h5.tmp.$dead"; echo live >"$T/v.h5.tmp.$$"
expect 0 '' --creates "$T/v.h5" --removes "$T/v.h5.tmp.$dead" -m "topo-voids: removes a dead run's v.h5.tmp.PID" -- "$B/topo-voids" -q "$t" -o "$T/v.h5"
check "leftover of the dead pid removed, of a live pid kept" bash -c "[ ! -e '$T/v.h5.tmp.$dead' ] && [ -e '$T/v.h5.tmp.$$' ]"
rm -f "$T/v.h5.tmp.$$"

# ---- two writers of one output
flock -o "$T/v.h5.lock" sleep 10 >"$H/holder.log" 2>&1 & holder=$!
for i in $(seq 50); do [ -e "$T/v.h5.lock" ] && break; sleep 0.05; done
expect 1 'being written by another process' -m "topo-voids: a second writer of v.h5 is refused" -- "$B/topo-voids" -q "$t" -o "$T/v.h5"
kill $holder; wait $holder 2>/dev/null
expect 0 '' --creates "$T/v.h5" --removes "$T/v.h5.lock" -m "topo-voids: a stale v.h5.lock does not block" -- "$B/topo-voids" -q "$t" -o "$T/v.h5"
check "lock file removed at exit" test ! -e "$T/v.h5.lock"
rm -f "$T/v.h5"

# a real second biaxial-load on the output of a running one is refused (the first one untouched)
"$B/biaxial-load" -q "$a" -o "$T/two.h5" -I 1e-5 --eps-max 5 --no-reverse 2>"$H/two.err" & first=$!
wait_tool $first "$B/biaxial-load"
for i in $(seq 100); do [ -e "$T/two.h5.lock" ] && break; sleep 0.02; done
expect 1 'two.h5: is being written by another process \(pid [0-9]+' -m "biaxial-load: a second run on the same output is refused" -- \
  "$B/biaxial-load" -q "$a" -o "$T/two.h5" -I 1e-5 --eps-max 5 --no-reverse
kill -TERM $first; wait $first; rc=$?
check "the first run then stops on SIGTERM as usual (exit 1, checkpoint, no lock left)" bash -c "[ $rc -eq 1 ] && [ -s '$T/two.h5.ckpt' ] && [ ! -e '$T/two.h5.lock' ] && [ ! -e '$T/two.h5' ]"
rm -f "$T"/two.h5*

# ---- signals
"$B/biaxial-load" -q "$a" -o "$T/sig.h5" -I 1e-4 --eps-max 5 2>"$H/sig.err" & pid=$!
wait_tool $pid "$B/biaxial-load"; kill -TERM $pid; wait $pid; rc=$?
check "biaxial-load: SIGTERM at once exits 1 (not 143), no trajectory" bash -c "[ $rc -eq 1 ] && [ ! -e '$T/sig.h5' ] && ! ls '$T' | grep -q 'sig.h5.tmp'"
rm -f "$T/sig.h5.ckpt"
"$B/biaxial-load" -q "$a" -o "$T/sig.h5" -I 1e-4 --eps-max 5 2>"$H/sig.err" & pid=$!
wait_tool $pid "$B/biaxial-load"; sleep 0.5; kill -INT $pid; wait $pid; rc=$?
check "biaxial-load: SIGINT while loading exits 1 with a checkpoint, no trajectory" bash -c "[ $rc -eq 1 ] && [ -s '$T/sig.h5.ckpt' ] && [ ! -e '$T/sig.h5' ]"
rm -f "$T/sig.h5.ckpt"
# the sidecar is a FIFO: the run blocks in its final write; a SIGTERM then still gives complete outputs and exit 1
mkfifo "$T/fin.h5.xdmf"
"$B/biaxial-load" -q "$a" -o "$T/fin.h5" -I 1e-2 --eps-max 0.2 --no-reverse 2>"$H/fin.err" & pid=$!
wait_tool $pid "$B/biaxial-load"
for i in $(seq 200); do [ -e "$T/fin.h5" ] && break; sleep 0.05; done
kill -TERM $pid; sleep 0.2; cat "$T/fin.h5.xdmf" >"$H/fin.xdmf"; wait $pid; rc=$?
check "biaxial-load: SIGTERM during the final write exits 1, outputs complete" bash -c "[ $rc -eq 1 ] && h5ls '$T/fin.h5/particles' >/dev/null && grep -q '</Xdmf>' '$H/fin.xdmf' && grep -q 'interrupted by signal 15' '$H/fin.err'"
rm -f "$T/fin.h5" "$T/fin.h5.xdmf" "$T/fin.h5.ckpt"

# ---- study-report: every input checked before the output folder is touched
mkdir -p "$T/study/tables"; echo old >"$T/study/tables/qp_all.csv"; echo old >"$T/study/report.md"
printf '{"a":' >"$T/trunc.json"
expect 1 'trunc.json: not a JSON object' -m "study-report: truncated --entropy JSON, tables and report kept" -- \
  "$B/study-report" -q --dense "$t" --entropy "$T/trunc.json" --out-dir "$T/study"
expect 1 'not an entropy-estimate output' -m "study-report: --entropy file of another tool refused" -- \
  "$B/study-report" -q --dense "$t" --entropy "$st" --out-dir "$T/study"
expect 1 'missing.json: No such file' -m "study-report: missing --stationarity, tables and report kept" -- \
  "$B/study-report" -q --dense "$t" --stationarity "$T/missing.json" --out-dir "$T/study"
printf '{"schema": "stationarity-test/1", "results": {"dense": 3}}' >"$T/odd.json"
expect 1 'odd.json: unexpected structure' -- "$B/study-report" -q --dense "$t" --stationarity "$T/odd.json" --out-dir "$T/study"
expect 0 '' --creates "$T/study" --creates "$T/new-study" -m "study-report: valid inputs write tables and report" -- \
  "$B/study-report" -q --dense "$t" --loose "$t" --stationarity "$st" --entropy "$e" --out-dir "$T/new-study"
check "study-report wrote both tables and the report" test -s "$T/new-study/report.md" -a -s "$T/new-study/tables/series_mean.csv"
rm -rf "$T/study" "$T/new-study" "$T/trunc.json" "$T/odd.json"

# ---- output paths are not parameters: same seed, another name -> no difference outside /provenance
expect 0 '' --creates "$T/v1.h5" -- "$B/topo-voids" -q "$t" -o "$T/v1.h5"
expect 0 '' --creates "$T/v2.h5" -- "$B/topo-voids" -q "$t" -o "$T/v2.h5"
check "topo-voids: h5diff --exclude-path /provenance of two output names" h5diff --exclude-path /provenance "$T/v1.h5" "$T/v2.h5"
expect 0 '' --creates "$T/a1.h5" --creates "$T/a1.data" -- "$B/gen-assembly" -q -n 50 --seed 5 -o "$T/a1.h5" --lammps-data "$T/a1.data"
expect 0 '' --creates "$T/a2.h5" -- "$B/gen-assembly" -q -n 50 --seed 5 -o "$T/a2.h5"
check "gen-assembly: h5diff --exclude-path /provenance of two output names" h5diff --exclude-path /provenance "$T/a1.h5" "$T/a2.h5"
check "provenance records the outputs" bash -c "h5dump -d /provenance '$T/a1.h5' | grep -q 'outputs'"
expect 0 '' --creates "$T/b1.h5" --creates "$T/b1.h5.xdmf" --creates "$T/b1.h5.strain.xdmf" -- "$B/biaxial-load" -q "$T/a1.h5" -o "$T/b1.h5" -I 1e-2 --eps-max 0.2 --no-reverse
expect 0 '' --creates "$T/b2.h5" --creates "$T/b2.h5.xdmf" --creates "$T/b2.h5.strain.xdmf" -- "$B/biaxial-load" -q "$T/a1.h5" -o "$T/b2.h5" -I 1e-2 --eps-max 0.2 --no-reverse
check "biaxial-load: h5diff --exclude-path /provenance of two output names" h5diff --exclude-path /provenance "$T/b1.h5" "$T/b2.h5"
rm -f "$T"/v[12].h5 "$T"/a[12].h5 "$T/a1.data" "$T"/b[12].h5*
expect 0 '' --creates "$T/e1.json" -- "$B/entropy-estimate" -q --samples "$s" --estimators knn --bootstrap 0 -o "$T/e1.json" --csv "$H/e1.csv"
check "entropy-estimate: --csv and -o are not parameters" bash -c "! grep -q -e '\"csv\"' -e '\"output\"' <(python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1]))[\"parameters\"]))' '$T/e1.json')"
rm -f "$T/e1.json"

# ---- --config: unknown keys and sections are errors, [tool] sections apply
printf 'area-tol = 1e-6\nbogus-key = 3\n' >"$T/c1.toml"
expect 2 "unknown key 'bogus-key'" -- "$B/topo-voids" -q --config "$T/c1.toml" "$t" -o "$T/v.h5"
printf '[topo-voids]\narea-tool = 1e-6\n' >"$T/c2.toml"
expect 2 "unknown key 'area-tool' in \\[topo-voids\\]" -- "$B/topo-voids" -q --config "$T/c2.toml" "$t" -o "$T/v.h5"
printf '[topo-void]\narea-tol = 1e-6\n' >"$T/c3.toml"
expect 2 'unknown section \[topo-void\]' -- "$B/topo-voids" -q --config "$T/c3.toml" "$t" -o "$T/v.h5"
printf 'area-tol = 1e-3\n[biaxial-load]\neps-max = 5\n[topo-voids]\narea-tol = -1\n' >"$T/c4.toml"
expect 2 'area-tol' -m "topo-voids: its [topo-voids] section applies (and wins over the top level)" -- \
  "$B/topo-voids" -q --config "$T/c4.toml" "$t" -o "$T/v.h5"
printf '[biaxial-load]\neps-max = 5\n[topo-voids]\narea-tol = 2e-7\n' >"$T/c5.toml"
expect 0 '' --creates "$T/v.h5" -m "topo-voids: [topo-voids] applies, [biaxial-load] skipped" -- "$B/topo-voids" -q --config "$T/c5.toml" "$t" -o "$T/v.h5"
check "the [topo-voids] value is the one recorded" bash -c "h5dump -d /parameters/topo-voids '$T/v.h5' | grep -q 'area-tol.:2e-07'"
rm -f "$T/v.h5" "$T"/c[1-5].toml

# ---- disk full (a small tmpfs mounted in T; root only)
mkdir "$T/full"
if mount -t tmpfs -o size=48k tmpfs "$T/full" 2>"$H/mount.err"; then
  on_exit "umount '$T/full'"
  echo keep >"$T/full/v.h5"; echo keep >"$T/full/old.txt"
  expect 1 'v.h5: disk full' -m "topo-voids: disk full, existing v.h5 and other files kept" -- "$B/topo-voids" -q "$t" -o "$T/full/v.h5"
  expect 1 'm.h5: disk full' -- "$B/extract-micro" -q "$t" "$v" -o "$T/full/m.h5"
  expect 1 'b.h5: disk full' -- "$B/biaxial-load" -q "$a" -o "$T/full/b.h5" -I 1e-2 --eps-max 0.2 --no-reverse
  expect 1 'g.h5: disk full' -- "$B/gen-assembly" -q -n 50 -o "$T/full/g.h5"
  yes x | head -c 40000 >"$T/full/filler"  # leaves a few KB: the JSON fits, the CSV does not
  expect 1 'e.csv: disk full' -m "entropy-estimate: CSV hits disk full, no JSON either" -- \
    "$B/entropy-estimate" -q --samples "$s" --estimators knn,kde,binning -o "$T/e.json" --csv "$T/full/e.csv"
  yes x | head -c 8192 >"$T/full/filler2" 2>/dev/null  # now full
  expect 1 'x.data: disk full' -m "gen-assembly: LAMMPS data hits disk full, no assembly either" -- \
    "$B/gen-assembly" -q -n 50 -o "$T/g.h5" --lammps-data "$T/full/x.data"
else
  skip "disk full on a small tmpfs" "cannot mount a tmpfs here ($(head -c 100 "$H/mount.err"))"
fi
