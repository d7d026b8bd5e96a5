#!/usr/bin/env bash
# Bad-input and output-safety harness of the tools (issue "trust"). A case file sources this:
#
#   source "$(dirname "$0")/lib.sh" "$1"        # $1 = directory of the tool binaries
#   a=$(fx_assembly)                             # fixtures: made once per case file, inside $T
#   expect 2 'same file as the input' -- "$B/topo-voids" "$a" -o "$a"
#   expect 0 '' --creates "$T/v.h5" -- "$B/topo-voids" -q "$(fx_traj)" -o "$T/v.h5"
#
# expect CODE REGEX [-m DESCRIPTION] [--creates PATH]... [--removes PATH]... [--stdin FILE] -- CMD ARGS...
#   snapshots (name, type, size, sha256 / link target) every entry under $T, runs CMD with
#   stderr captured (stdin empty unless --stdin), asserts the exit code, that stderr matches the
#   extended REGEX (empty REGEX: not checked) and that the snapshot of $T is unchanged, except
#   the --creates paths (which must exist afterwards) and --removes paths (which must be gone).
#   Prints `ok N - description` or `not ok`
#   with the reason; the last run's stdout/stderr stay in $OUT / $ERR.
# check DESCRIPTION CMD ARGS...   one case that passes when CMD exits 0 (for custom assertions)
# skip DESCRIPTION REASON         a case that cannot run here (TAP "# SKIP")
# At exit: "N cases, F failed", and the case file fails (exit 1) if any case failed.
# FIFOs and symlinks are only ever made inside $T; no case touches a real device.
set -u
B=$(realpath "${1:?usage: case file BIN_DIR}")
T=$(mktemp -d "${TMPDIR:-/tmp}/trust.XXXXXX")
H=$(mktemp -d "${TMPDIR:-/tmp}/trust-harness.XXXXXX")  # the harness's own files, outside $T
OUT=$H/stdout ERR=$H/stderr
export SOURCE_DATE_EPOCH=1700000000
_n=0 _failed=0
_cleanup_hooks=()
on_exit() { _cleanup_hooks+=("$1"); }  # a case file's own cleanup (e.g. umount), run first
_main_pid=$$
_finish() {
  [ "$BASHPID" = "$_main_pid" ] || return 0  # a background subshell killed before its exec
  local h l
  for h in "${_cleanup_hooks[@]+"${_cleanup_hooks[@]}"}"; do eval "$h"; done
  if [ -s "$H/fx_failed" ]; then
    while IFS= read -r l; do _fail "$l"; done <"$H/fx_failed"
  fi
  rm -rf "$T" "$H"
  echo "# $_n cases, $_failed failed"
  [ "$_failed" -eq 0 ] && [ "$_n" -gt 0 ]
}
trap '_finish; exit $?' EXIT

_pass() { _n=$((_n + 1)); echo "ok $_n - $1"; }
_fail() {
  _n=$((_n + 1)); _failed=$((_failed + 1)); echo "not ok $_n - $1"
  shift; local l; for l in "$@"; do printf '#   %s\n' "$l"; done
}
skip() { _n=$((_n + 1)); echo "ok $_n - $1 # SKIP $2"; }
check() { local d=$1; shift; if "$@" >"$H/check.out" 2>"$H/check.err"; then _pass "$d"; else _fail "$d" "check failed: $*" "$(head -c 600 "$H/check.err")"; fi; }
# wait_tool PID BINARY: wait until the background PID runs BINARY and catches SIGTERM (its runner
# is up), so a signal sent next reaches the tool, not the shell about to start it
wait_tool() {
  local i m exe; exe=$(realpath "$2")
  for i in $(seq 500); do
    m=$(awk '/^SigCgt:/ { print $2 }' "/proc/$1/status" 2>/dev/null)
    [ "$(readlink "/proc/$1/exe" 2>/dev/null)" = "$exe" ] && [ -n "$m" ] && (( (16#$m >> 14) & 1 )) && return 0
    sleep 0.01
  done
  return 1
}

# One line per entry under $T: path, type, size, content hash (regular) or target (symlink).
# Never reads a FIFO or device (only regular files are hashed).
snapshot() {
  (cd "$T" && find . -mindepth 1 -printf '%P\t%y\t%s\t%l\n' | LC_ALL=C sort | while IFS=$'\t' read -r p y s l; do
    if [ "$y" = f ]; then printf '%s\tf\t%s\t%s\n' "$p" "$s" "$(sha256sum <"$p" | cut -d' ' -f1)"
    elif [ "$y" = d ]; then printf '%s\td\n' "$p"
    else printf '%s\t%s\t%s\n' "$p" "$y" "$l"; fi
  done)
}

_rel() { local p=$1; p=${p#"$T"/}; echo "$p"; }
_describe() {  # short description from the command line: tool name and args, $T shown as T
  local s="" a
  for a in "$@"; do a=${a//"$T"/T}; a=${a//"$B"\//}; s+="$a "; done
  echo "${s% }"
}

expect() {
  local code=$1 re=$2; shift 2
  local desc="" stdin="" creates=() removes=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do
    case $1 in
      -m) desc=$2; shift 2 ;;
      --creates) creates+=("$(_rel "$2")"); shift 2 ;;
      --removes) removes+=("$(_rel "$2")"); shift 2 ;;
      --stdin) stdin=$2; shift 2 ;;
      *) echo "expect: unknown option $1" >&2; exit 2 ;;
    esac
  done
  shift  # --
  [ -n "$desc" ] || desc=$(_describe "$@")
  desc="$desc: exit $code"
  snapshot >"$H/before"
  local rc
  if [ -n "$stdin" ]; then timeout -k 5 120 "$@" <"$stdin" >"$OUT" 2>"$ERR"; rc=$?
  else timeout -k 5 120 "$@" < <(:) >"$OUT" 2>"$ERR"; rc=$?; fi
  snapshot >"$H/after"
  local why=()
  [ "$rc" -eq "$code" ] || why+=("exit $rc, expected $code")
  if [ -n "$re" ] && ! grep -Eq -- "$re" "$ERR"; then why+=("stderr does not match /$re/"); fi
  local c filt_b filt_a
  filt_b=$(cat "$H/before") filt_a=$(cat "$H/after")
  for c in "${removes[@]+"${removes[@]}"}"; do
    [ -e "$T/$c" ] && why+=("$c was not removed")
    filt_b=$(printf '%s\n' "$filt_b" | awk -F'\t' -v c="$c" '$1 != c')
    filt_a=$(printf '%s\n' "$filt_a" | awk -F'\t' -v c="$c" '$1 != c')
  done
  for c in "${creates[@]+"${creates[@]}"}"; do
    [ -e "$T/$c" ] || [ -L "$T/$c" ] || why+=("$c was not created")
    filt_b=$(printf '%s\n' "$filt_b" | awk -F'\t' -v c="$c" '$1 != c && index($1, c "/") != 1')
    filt_a=$(printf '%s\n' "$filt_a" | awk -F'\t' -v c="$c" '$1 != c && index($1, c "/") != 1')
  done
  if [ "$filt_b" != "$filt_a" ]; then
    why+=("files changed under T:")
    local l
    while IFS= read -r l; do why+=("  $l"); done < <(diff <(printf '%s\n' "$filt_b") <(printf '%s\n' "$filt_a") | grep '^[<>]' | head -10)
  fi
  if [ ${#why[@]} -eq 0 ]; then _pass "$desc"
  else _fail "$desc" "${why[@]}" "stderr: $(head -c 400 "$ERR")"; fi
}

# ------------------------------------------------------------------ fixtures (made once, in $T/fx)
# Small valid files made with the tools themselves (a few seconds in all). Each maker prints the
# path; a failure to make a fixture is counted as a failed case at exit.
FX=$T/fx
_fx() {  # _fx NAME CMD...: run CMD once to make $FX/NAME
  local name=$1; shift
  if [ ! -e "$FX/$name" ]; then
    mkdir -p "$FX"
    if ! "$@" >"$H/fx.log" 2>&1 || [ ! -e "$FX/$name" ]; then
      # makers run in $(...): record the failure for _finish, which counts it
      printf '%s\n' "fixture $name: $(_describe "$@"): $(head -c 300 "$H/fx.log")" >>"$H/fx_failed"
      echo "$FX/$name"
      return 1
    fi
  fi
  echo "$FX/$name"
}
fx_assembly() { _fx a.h5 "$B/gen-assembly" -q -n 60 --seed 3 -o "$FX/a.h5"; }
fx_traj() {  # 1 % forward, back to 0.5 %, 4 snapshots, bulk sample every 20 steps (+ t.h5.xdmf)
  local a; a=$(fx_assembly)
  _fx t.h5 "$B/biaxial-load" -q "$a" -o "$FX/t.h5" -I 1e-2 --eps-max 1 --eps-end 0.5 \
    --snapshots-forward 0,0.5,1 --snapshots-reverse 0.75 --series-every 20
}
fx_voids() { local t; t=$(fx_traj); _fx v.h5 "$B/topo-voids" -q "$t" -o "$FX/v.h5"; }
fx_micro() {
  local t v; t=$(fx_traj); v=$(fx_voids)
  _fx m.h5 "$B/extract-micro" -q "$t" "$v" -o "$FX/m.h5"
}
fx_samples() {  # 200 rows of 2 columns, deterministic
  _fx s.txt awk -v o="$FX/s.txt" 'BEGIN { srand(1); for (i = 0; i < 200; i++) print rand(), rand() > o }'
}
fx_entropy() {
  local s; s=$(fx_samples)
  _fx e.json "$B/entropy-estimate" -q --samples "$s" --estimators knn --bootstrap 0 -o "$FX/e.json"
}
# stationarity-test options that fit fx_traj's short strain range
STAT_WINDOWS=(--intervals 0:0.5,0.5:0.9 --ensemble-strain 0.9 --time-window 0.3:0.9
              --forward-window 0.3:0.9 --reverse-window 0.5:0.9 --bootstrap 100)
fx_stationarity() {
  local t; t=$(fx_traj)
  _fx st.json "$B/stationarity-test" -q --dense "$t" "$t" --loose "$t" "$t" "${STAT_WINDOWS[@]}" -o "$FX/st.json"  # 2 specimens per density
}
