#!/usr/bin/env bash
# Exit codes and messages of the shared runner (style.md: 0 ok, 1 data error, 2 usage error).
set -u
P=$1; T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
expect() { local want=$1; shift; "$@" >"$T/out" 2>"$T/err"; local rc=$?; [ $rc -eq $want ] || fail "'$*' exited $rc, expected $want: $(cat $T/err)"; }
expect 0 "$P" --help;        grep -q "Exercise the shared tool runner" "$T/out" || fail "--help not on stdout"
expect 0 "$P" --version;     grep -q "runner-probe (granular toolkit)" "$T/out" || fail "--version text"
expect 0 "$P";               grep -q '"x":1.5' "$T/out" || fail "resolved options missing default: $(cat $T/out)"
# list options are JSON lists (default or given); a resolved value appears once, under the option's spelling
grep -q '"empty-list":\[\]' "$T/out" && grep -q '"pairs":\["20:25","25:30"\]' "$T/out" || fail "list defaults not lists: $(cat $T/out)"
grep -q '"count-large":7' "$T/out" && ! grep -q 'count_large' "$T/out" || fail "resolved option twice: $(cat $T/out)"
expect 0 "$P" --pairs 1:2;  grep -q '"pairs":\["1:2"\]' "$T/out" || fail "one given list value not a list: $(cat $T/out)"
expect 1 "$P" --mode data;   grep -qx "runner-probe: in.h5: bad things" "$T/err" || fail "data error format: $(cat $T/err)"
expect 2 "$P" --mode usage;  grep -q "^runner-probe: --mode usage" "$T/err" || fail "usage error format"
expect 1 "$P" --mode crash;  grep -q "^runner-probe: error: boom" "$T/err" || fail "std::exception format"
expect 2 "$P" --bogus;       grep -q "^runner-probe: " "$T/err" || fail "unknown option message"
expect 2 "$P" -x -3
printf 'x = 4.5\n' > "$T/cfg.toml"
expect 0 "$P" --config "$T/cfg.toml"; grep -q '"x":4.5' "$T/out" || fail "--config not applied"
expect 0 "$P" --config "$T/cfg.toml" -x 2; grep -q '"x":2' "$T/out" || fail "command line must win over --config"
# a failure after a partial write leaves no file, and an existing file is untouched
echo keep > "$T/o.h5"
expect 1 "$P" --mode write -x 3 -o "$T/o.h5"
[ "$(cat $T/o.h5)" = keep ] || fail "existing output was clobbered by a failed run"
ls "$T" | grep -q tmp && fail "temporary left behind"
expect 0 "$P" --mode write -x 1 -o "$T/o.h5"
h5ls "$T/o.h5" | grep -q data || fail "output not written"
# SIGTERM and SIGINT while a writer is open: non-zero exit, no temporary, old file kept
for sig in TERM INT; do
  echo keep > "$T/s.h5"; : > "$T/err"
  "$P" --mode hang -o "$T/s.h5" 2>"$T/err" & pid=$!
  for i in $(seq 50); do grep -q writing "$T/err" 2>/dev/null && break; sleep 0.1; done
  kill -$sig $pid; wait $pid; rc=$?
  [ $rc -ne 0 ] || fail "SIG$sig: exit 0"
  [ "$(cat $T/s.h5)" = keep ] || fail "SIG$sig: existing output clobbered"
  ls "$T" | grep -q tmp && fail "SIG$sig: temporary left behind"
done
# SIGTERM after the outputs are prepared, before they are put in place: exit 1, none written
echo keep > "$T/c.h5"
expect 1 "$P" --mode sigcommit -o "$T/c.h5"
grep -q "interrupted by signal 15 before the outputs were written" "$T/err" || fail "sigcommit message: $(cat $T/err)"
[ "$(cat $T/c.h5)" = keep ] || fail "sigcommit: output replaced"
ls "$T" | grep -q -e tmp -e lock && fail "sigcommit: temporary or lock left behind"
echo "runner: all checks passed"
