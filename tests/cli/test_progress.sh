#!/usr/bin/env bash
# Progress on stderr (cli/progress.hpp) of real tools: not on a terminal a line per stage (plus at
# most one per GRAN_PROGRESS_INTERVAL), naming the stage and its total; on a pseudo-terminal one
# rewritten line; nothing with -q; stdout untouched; the outputs the same whatever is printed.
set -u
BIN=$1; FIX=$2; T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
same_h5() { h5diff -q --exclude-path /provenance --exclude-path /h5md/creator "$1" "$2" || fail "$1 and $2 differ: $3"; }
cd "$T"

# gen-assembly: three phases, each a stage; default interval (60 s) -> one line each + "wrote"
"$BIN/gen-assembly" --preset dense --seed 3 -n 60 -o a.h5 >out.txt 2>err.txt || fail "gen-assembly: $(cat err.txt)"
[ ! -s out.txt ] || fail "progress on stdout: $(cat out.txt)"
[ "$(wc -l <err.txt)" -eq 4 ] || fail "gen-assembly: expected 3 stage lines + 1, got: $(cat err.txt)"
for s in compaction seizing relaxation; do grep -Eq "^gen-assembly: a.h5: $s: done in [0-9.hms]+, step [0-9]+$" err.txt || fail "no final line of $s: $(cat err.txt)"; done
grep -q $'\r' err.txt && fail "carriage return in a non-terminal log"
# a short interval: periodic lines name the stage, a percent, elapsed and an ETA
GRAN_PROGRESS_INTERVAL=0.05 "$BIN/gen-assembly" --preset dense --seed 3 -n 60 -o b.h5 2>err2.txt || fail "gen-assembly (interval)"
grep -Eq '^gen-assembly: b.h5: seizing: [0-9]+%, elapsed [0-9.hms]+, ETA ([0-9.hms]+|--), step [0-9]+' err2.txt || fail "no periodic line: $(cat err2.txt)"
"$BIN/gen-assembly" -q --preset dense --seed 3 -n 60 -o c.h5 2>err3.txt || fail "gen-assembly -q"
[ ! -s err3.txt ] || fail "-q printed: $(cat err3.txt)"
same_h5 a.h5 b.h5 "progress changed the output"
same_h5 a.h5 c.h5 "-q changed the output"

# entropy-estimate on the tiny fixture: one stage with the (quantity, snapshot, family) total
for k in 001 002; do
  "$BIN/topo-voids" "$FIX/traj-$k.h5" -o v$k.h5 2>>topo.err || fail "topo-voids: $(cat topo.err)"
  "$BIN/extract-micro" -q "$FIX/traj-$k.h5" v$k.h5 -o m$k.h5 || fail extract-micro
done
grep -Eq '^topo-voids: v00[12].h5: voids: done ([0-9]+)/\1 frames in ' topo.err || fail "topo-voids stage line: $(cat topo.err)"
[ "$(wc -l <topo.err)" -eq 4 ] || fail "topo-voids: one stage line + 'wrote' per run expected: $(cat topo.err)"
E=(--study m001.h5 m002.h5 --estimators plugin,binning --bootstrap 2 --cs-forward 5:6 --cs-reverse 4:5)
"$BIN/entropy-estimate" "${E[@]}" -o e1.json >out.txt 2>err.txt || fail "entropy-estimate: $(cat err.txt)"
[ ! -s out.txt ] || fail "entropy-estimate progress on stdout"
grep -Eq '^entropy-estimate: e1.json: estimates: done ([0-9]+)/\1 estimates in [0-9.hms]+' err.txt || fail "estimates line: $(cat err.txt)"
[ "$(grep -c estimates: err.txt)" -eq 1 ] || fail "more than one estimates line at the default interval: $(cat err.txt)"
[ "$(wc -l <err.txt)" -le 3 ] || fail "entropy-estimate log too long: $(cat err.txt)"
"$BIN/entropy-estimate" -q "${E[@]}" -o e2.json 2>err2.txt || fail "entropy-estimate -q"
[ ! -s err2.txt ] || fail "entropy-estimate -q printed: $(cat err2.txt)"
python3 - e1.json e2.json <<'PY' || fail "progress changed the entropy results"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
for d in (a, b): d.pop("provenance", None)
sys.exit(a != b)
PY

# a pseudo-terminal: one line rewritten with CR + clear-to-end-of-line, final lines kept
if command -v script >/dev/null 2>&1; then
  script -qec "'$BIN/entropy-estimate' ${E[*]} -o e3.json" /dev/null >tty.txt 2>&1 </dev/null || fail "entropy-estimate on a pty: $(cat tty.txt)"
  grep -q $'\rentropy-estimate: e3.json: estimates: 0/[0-9]* estimates (0%), elapsed [0-9.]*s, ETA --\e\[K' tty.txt || fail "no terminal line: $(cat -A tty.txt)"
  grep -q $'\rentropy-estimate: e3.json: estimates: done [0-9]*/[0-9]* estimates in .*\e\[K' tty.txt || fail "no final terminal line: $(cat -A tty.txt)"
else
  echo "skipped the pseudo-terminal part: no 'script' (util-linux) on this machine"
fi
echo "progress: all checks passed"
