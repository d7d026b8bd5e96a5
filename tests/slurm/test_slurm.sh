#!/usr/bin/env bash
# slurm_cluster_path: the study under a real single-node Slurm, submitted with the repository's
# own examples/slurm/study.sbatch (issue #6).
#   1. starts munged + slurmctld + slurmd (scripts/slurm/slurm-up.sh) in a temporary folder,
#      installing Debian's packages when missing;
#   2. runs the study without Slurm (the reference), counting its heavy stages;
#   checks the script's own #SBATCH lines with sbatch --test-only;
#   A. submits the study unchanged: the job must end COMPLETED, every heavy stage must have run as
#      its own job step, and the outputs must equal the reference (HDF5 by h5diff without
#      /provenance, JSON without its "provenance" key);
#   B. submits it afresh with one specimen's stage made to fail: the job must end FAILED and its
#      log must name that specimen on make's error line;
#   C. re-submits B: COMPLETED, nothing finished by B is rewritten (inode, mtime, size), each stage
#      runs exactly once over B + C, the outputs equal the reference;
#   D. re-submits again: COMPLETED with no stage run and no file touched;
#   E. submits it afresh and cancels the job once a third of the stages are done (as a time limit
#      would): CANCELLED; re-submitted (E2) it completes, keeps the files made before the cancel
#      (but those of a stage finishing as the signal came, which make deletes), runs only what was
#      missing, and its outputs equal the reference;
#   checks that stages ran concurrently inside an allocation (make -j with srun --exact);
#   and stops every daemon by PID (trap, plus a watchdog should this shell be killed).
# Every run writes to the same OUT folder, moved aside after it: the tools record their resolved
# options, output paths included, so "the same study" means the same command line.
# Exit 0 pass, 1 fail, 77 skip (not root, not Debian, apt unavailable): the reason is printed.
#
# Usage: test_slurm.sh [--study fake|real] [--src DIR] [--build DIR] [--specimens N]
#                      [--fail-match STRING] [--keep]
#   fake (default; env SLURM_TEST_STUDY): tests/slurm/fake-study.mk, a stand-in with the study
#     Makefile's interface; real: `make study SCALE=tiny` of the repository (BUILD=--build).
#   --fail-match: a string in the command line of one specimen's stage, which is made to fail
#     (default SLURM_TEST_FAIL_MATCH or loose/traj-002: biaxial loading of loose specimen 002).
#   real mode only: SLURM_TEST_STUDY_ARGS (more make arguments, e.g. "ESTIMATORS=plugin"),
#   SLURM_TEST_MAKEFILE (another makefile than the repository's, for trying changes).
#   SLURM_TEST_DROP_KEYS=k1,k2: JSON keys (any depth) left out of the comparison (default none).
#   Budget: SLURM_TEST_BUDGET seconds (default 780) for the whole test; ends in a clean failure.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../.." && pwd)
study=${SLURM_TEST_STUDY:-fake}
build=
specimens=2
fail_match=${SLURM_TEST_FAIL_MATCH:-}
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --study) study=$2; shift 2 ;;
    --src) src=$(cd "$2" && pwd); shift 2 ;;
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --specimens) specimens=$2; shift 2 ;;
    --fail-match) fail_match=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "test_slurm: unknown argument $1" >&2; exit 2 ;;
  esac
done
case "$study" in fake|real) ;; *) echo "test_slurm: --study fake|real" >&2; exit 2 ;; esac
[ -n "$fail_match" ] || fail_match=loose/traj-002
export PATH=$PATH:/usr/sbin:/sbin

skip() { echo "SKIP slurm_cluster_path: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "not root (a real slurmd must run as root)"
have_pkgs=1
for p in munge slurmctld slurmd slurm-client; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || have_pkgs=0
done
if [ $have_pkgs -eq 0 ]; then
  [ -r /etc/debian_version ] || skip "not Debian (the test installs Debian's munge and Slurm)"
  command -v apt-get >/dev/null || skip "apt-get unavailable to install munge and Slurm"
fi
for c in make h5diff python3; do command -v $c >/dev/null || skip "$c not found"; done

# Nothing from an enclosing job or the caller's settings may leak into ours.
for v in $(compgen -e | grep -E '^(SLURM_|SBATCH_|SRUN_|SALLOC_|STUDY_|STAGE_)' | grep -v '^SLURM_TEST_' || true); do
  unset "$v"
done

t0=$(date +%s)
deadline=$(( t0 + ${SLURM_TEST_BUDGET:-780} ))
tmp=$(mktemp -d /tmp/gran-slurm-test.XXXXXX)
chmod 0755 "$tmp"   # munge's socket lives below: every folder above it world-executable
slurm=$tmp/slurm
# Every run writes to the same OUT, moved aside after it: the tools record their resolved options,
# output paths included, so "the same study" means the same command line, OUT included.
out=$tmp/out
ntasks=$(nproc); [ "$ntasks" -gt 4 ] && ntasks=4
fails=0 passes=0 daemon_pids=
ok()  { passes=$((passes + 1)); echo "ok - $*" >&2; }
bad() { fails=$((fails + 1)); echo "not ok - $*" >&2; }
die() { bad "$*"; exit 1; }

cleanup() {
  rc=$?
  trap - EXIT INT TERM
  if [ -d "$slurm" ]; then
    "$src/scripts/slurm/slurm-down.sh" "$slurm" || true
    left=
    for pid in $daemon_pids; do
      st=$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null || echo gone)
      case "$st" in gone|Z|X) ;; *) left="$left $pid"; kill -KILL "$pid" 2>/dev/null || true ;; esac
    done
    if [ -n "$left" ]; then echo "not ok - daemons still running after slurm-down:$left (killed)"; rc=1
    elif [ -n "$daemon_pids" ]; then echo "ok - every daemon stopped (pids $daemon_pids)"; fi
  fi
  [ $rc -eq 0 ] && [ $fails -gt 0 ] && rc=1
  if [ $rc -ne 0 ] && [ $rc -ne 77 ] && [ $fails -eq 0 ]; then
    fails=1; echo "not ok - the test stopped early (exit $rc; see the messages above)" >&2
  fi
  if [ $rc -eq 0 ] && [ $keep -eq 0 ]; then rm -rf "$tmp"; else echo "test_slurm: files kept in $tmp"; fi
  echo "test_slurm: $study study, $(( $(date +%s) - t0 )) s"
  [ $rc -eq 77 ] || echo "$passes passed, $fails failed"
  exit $rc
}
trap cleanup EXIT
trap 'echo "test_slurm: interrupted"; exit 1' INT TERM
set -E
trap 'rc_=$?; [ "$BASH_SUBSHELL" -eq 0 ] && fails=$((fails + 1)) && echo "not ok - unexpected failure (exit $rc_) at line $LINENO: $BASH_COMMAND" >&2' ERR

# ---- the study, with Slurm or without -------------------------------------------------------
# A transparent wrapper for heavy recipes: records every stage it runs (one file each: job, step,
# times, command line, exit code) and can make the stage of one specimen fail (STAGE_FAIL).
wrap=$tmp/stage-wrap.sh
cat >"$wrap" <<'EOF'
#!/usr/bin/env bash
rec=$(mktemp "$STAGE_DIR/rec.XXXXXXXX")
printf 'job=%s\nstep=%s\nstart=%s\nargs=%s\n' "${SLURM_JOB_ID:-none}" "${SLURM_STEP_ID:-none}" \
  "$(date +%s.%N)" "$*" >"$rec"
if [ -n "${STAGE_FAIL:-}" ]; then
  case " $* " in *"$STAGE_FAIL"*)
    echo "stage-wrap: this stage fails on purpose (test of the failure path)" >&2
    printf 'end=%s\nrc=3\n' "$(date +%s.%N)" >>"$rec"; exit 3 ;;
  esac
fi
"$@"; rc=$?
printf 'end=%s\nrc=%s\n' "$(date +%s.%N)" "$rc" >>"$rec"
exit $rc
EOF
chmod 0755 "$wrap"

if [ "$study" = fake ]; then
  makefile=tests/slurm/fake-study.mk
  knobs=(SPECIMENS="$specimens")
  env_knobs=(STUDY_MAKEFILE="$makefile" STUDY_SPECIMENS="$specimens")
  job_minutes=5
else
  # The tools of this build, as they are: -o build -o deps keeps make from reconfiguring and
  # rebuilding the tree ctest is running from (the study Makefile's tools depend on `build`).
  [ -n "$build" ] || build=$src/build
  for t in gen-assembly biaxial-load topo-voids extract-micro entropy-estimate stationarity-test \
           draw-assembly study-report; do
    [ -x "$build/bin/$t" ] || { echo "not ok - tool $build/bin/$t not built" >&2; exit 1; }
  done
  makefile=${SLURM_TEST_MAKEFILE:-}
  read -r -a more <<<"${SLURM_TEST_STUDY_ARGS:-}"
  knobs=(SCALE=tiny SPECIMENS="$specimens" BUILD="$build" -o build -o deps "${more[@]}")
  env_knobs=(STUDY_SCALE=tiny STUDY_SPECIMENS="$specimens"
             STUDY_ARGS="BUILD=$build -o build -o deps ${SLURM_TEST_STUDY_ARGS:-}"
             ${makefile:+STUDY_MAKEFILE="$makefile"})
  job_minutes=$(( (deadline - $(date +%s)) / 60 ))
fi

# Records of a run: count of stages that exited 0, their command lines.
done_recs() { grep -l '^rc=0$' "$tmp/stages/$1"/rec.* 2>/dev/null || true; }
completed() { done_recs "$1" | wc -l; }
completed_args() { for f in $(done_recs "$1"); do sed -n 's/^args=//p' "$f"; done | sort; }
snapshot() { (cd "$1" && find . -type f -printf '%P %i %T@ %s\n' | sort); }

# ---- Slurm ------------------------------------------------------------------------------------
# A watchdog outside this process group stops the daemons should this shell be killed (ctest's
# timeout kills without a trap). It exits as soon as this shell is gone.
down=$src/scripts/slurm/slurm-down.sh
setsid bash -c 'while kill -0 "$1" 2>/dev/null; do sleep 1; done; [ -d "$3" ] && "$2" "$3"' \
  watchdog $$ "$down" "$slurm" </dev/null >/dev/null 2>&1 &
up_rc=0
up_out=$("$src/scripts/slurm/slurm-up.sh" "$slurm") || up_rc=$?
daemon_pids=$(cat "$slurm"/run/*.pid 2>/dev/null | tr '\n' ' ' || true)
[ $up_rc -eq 77 ] && skip "slurm-up.sh could not prepare Slurm (reason above)"
[ $up_rc -eq 0 ] || die "slurm-up.sh failed (exit $up_rc)"
eval "$up_out"
export SLURM_CONF
ok "Slurm up: node idle (daemons $daemon_pids)"

echo "test_slurm: reference run without Slurm ($study study, make -j $ntasks)"
mkdir -p "$tmp/stages/ref" "$tmp/logs"
if ! STAGE_DIR=$tmp/stages/ref timeout $(( deadline - $(date +%s) )) \
     make -C "$src" ${makefile:+-f "$makefile"} -j "$ntasks" RUN="$wrap" study OUT="$out" "${knobs[@]}" \
     </dev/null >"$tmp/logs/ref.log" 2>&1; then
  tail -n 40 "$tmp/logs/ref.log"
  die "the study fails without Slurm (log above): nothing to compare against"
fi
mv "$out" "$tmp/ref"
n_ref=$(completed ref)
[ "$n_ref" -gt 0 ] || die "the reference run ran no heavy stage through RUN"
echo "test_slurm: reference done, $n_ref heavy stages, $(( $(date +%s) - t0 )) s"

submit() {  # name VAR=value... ; prints the job id
  local name=$1 out; shift
  out=$(env "$@" sbatch --parsable --job-name="gran-test-$name" -n "$ntasks" -c 1 \
        --time="$job_minutes" --output="$tmp/logs/$name-%j.log" --chdir="$src" \
        "$src/examples/slurm/study.sbatch" </dev/null) || die "sbatch refused job $name"
  echo "${out%%;*}"
}
job_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n1; }
wait_job() {  # id name ; prints the final state
  local st
  while :; do
    st=$(squeue -h -j "$1" -o %T 2>/dev/null || true)
    case "$st" in ''|COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED) break ;; esac
    if [ "$(date +%s)" -ge "$deadline" ]; then
      scancel "$1" 2>/dev/null || true
      tail -n 30 "$tmp/logs/$2-$1.log" >&2 || true
      die "job $2 ($1) still $st when the test budget ran out"
    fi
    sleep 0.5
  done
  st=$(job_state "$1")
  [ -n "$st" ] || die "scontrol show job $1 ($2) knows no such job"
  echo "$st"
}
run_job() {  # name expected-state VAR=value... ; sets job, log
  local name=$1 want=$2 st s; shift 2
  s=$(date +%s)
  job=$(submit "$name" "$@")
  st=$(wait_job "$job" "$name")
  log=$tmp/logs/$name-$job.log
  if [ "$st" = "$want" ]; then
    ok "job $name ($job) ended $st in $(( $(date +%s) - s )) s"
  else
    echo "---- $log (tail)"; tail -n 40 "$log" || true
    scontrol show job "$job" | grep -E 'JobState|ExitCode|Reason' || true
    die "job $name ($job) ended $st, expected $want"
  fi
}
compare() {  # dir label
  local drop=() k
  for k in ${SLURM_TEST_DROP_KEYS:+${SLURM_TEST_DROP_KEYS//,/ }}; do drop+=(--drop-key "$k"); done
  if python3 "$here/compare_outputs.py" "$tmp/ref" "$1" "${drop[@]}" >"$tmp/logs/compare-$2.txt" 2>&1; then
    ok "$2: outputs equal the run without Slurm ($(tail -n1 "$tmp/logs/compare-$2.txt" | sed 's/^compare_outputs: //'))"
  else
    cat "$tmp/logs/compare-$2.txt"; bad "$2: outputs differ from the run without Slurm"
  fi
}

# The script's own #SBATCH lines are valid (all kept but the task count, which this node caps).
if t=$(cd "$tmp" && sbatch --test-only -n "$ntasks" "$src/examples/slurm/study.sbatch" 2>&1 </dev/null) &&
   echo "$t" | grep -q 'to start at'; then ok "study.sbatch's #SBATCH lines accepted (sbatch --test-only)"
else echo "$t"; bad "sbatch --test-only refuses study.sbatch's #SBATCH lines"; fi

# A. the script as users submit it.
run_job A COMPLETED "${env_knobs[@]}" STUDY_OUT="$out"
compare "$out" A
steps=$(grep -c "launch task StepId=$job\.[0-9]" "$slurm/log/slurmd.log" || true)
if [ "$steps" -eq "$n_ref" ]; then ok "A: each of the $n_ref heavy stages ran as its own job step"
else bad "A: $steps job steps for $n_ref heavy stages"; fi
grep -q "make .*-j $ntasks RUN=\"srun -n1 -c1 --exact\" study" "$log" \
  && ok "A: the log shows make -j $ntasks RUN=\"srun -n1 -c1 --exact\"" || bad "A: log lacks the make command line"

mv "$out" "$tmp/A"

# B. one specimen's stage fails inside the allocation.
mkdir -p "$tmp/stages/B" "$tmp/stages/C" "$tmp/stages/D"
wrapped="srun -n1 -c1 --exact $wrap"
run_job B FAILED "${env_knobs[@]}" STUDY_OUT="$out" STUDY_RUN="$wrapped" STAGE_DIR="$tmp/stages/B" STAGE_FAIL="$fail_match"
if grep -E "^make(\[[0-9]+\])?: \*\*\* \[.*${fail_match}.*\] Error" "$log" >"$tmp/logs/B-named.txt"; then
  ok "B: the log names the failing specimen: $(head -n1 "$tmp/logs/B-named.txt")"
else
  tail -n 20 "$log"; bad "B: no make error line naming $fail_match in $log"
fi
grep -q '^rc=3$' "$tmp"/stages/B/rec.* || bad "B: no stage matched '$fail_match' (nothing was made to fail)"
n_b=$(completed B)
[ "$n_b" -lt "$n_ref" ] || bad "B: all $n_b stages completed despite the failure"
if grep -h '^step=' "$tmp"/stages/B/rec.* | grep -q 'step=none'; then bad "B: a stage ran outside a job step"
else ok "B: every stage ran inside a job step ($n_b completed before the failure ended the job)"; fi
snap_b=$(snapshot "$out")

# C. re-submitting resumes: what B finished is not redone.
run_job C COMPLETED "${env_knobs[@]}" STUDY_OUT="$out" STUDY_RUN="$wrapped" STAGE_DIR="$tmp/stages/C"
snap_c=$(snapshot "$out")
changed=$(comm -23 <(echo "$snap_b") <(echo "$snap_c") | wc -l)
n_c=$(completed C)
if [ "$changed" -eq 0 ]; then ok "C: none of the $(echo "$snap_b" | grep -c .) files B finished was rewritten"
else comm -23 <(echo "$snap_b") <(echo "$snap_c") | head; bad "C: $changed files of B were rewritten"; fi
redone=$(comm -12 <(completed_args B) <(completed_args C) | wc -l)
if [ "$n_c" -ge 1 ] && [ $((n_b + n_c)) -eq "$n_ref" ] && [ "$redone" -eq 0 ]; then
  ok "C: resumed with the $n_c missing stages ($n_b + $n_c = $n_ref, none run twice)"
else bad "C: B ran $n_b, C ran $n_c (reference $n_ref), $redone run twice"; fi
compare "$out" C

# D. a finished study is not redone.
run_job D COMPLETED "${env_knobs[@]}" STUDY_OUT="$out" STUDY_RUN="$wrapped" STAGE_DIR="$tmp/stages/D"
n_d=$(ls "$tmp/stages/D" | wc -l)
snap_d=$(snapshot "$out")
if [ "$n_d" -eq 0 ] && [ "$snap_d" = "$snap_c" ]; then ok "D: re-submitting a finished study runs nothing and touches no file"
else bad "D: $n_d stages ran, files changed: $(comm -3 <(echo "$snap_c") <(echo "$snap_d") | wc -l)"; fi

mv "$out" "$tmp/B"

# E. a job cancelled midway (as at its time limit) resumes on re-submission and ends with the
# same outputs: make deletes what it was making, finished files stay, nothing half-written remains.
mkdir -p "$tmp/stages/E" "$tmp/stages/E2"
(cd "$tmp/ref" && find . -type f -printf '%P\n' | sort) >"$tmp/ref.list"
known() { snapshot "$1" | awk 'NR==FNR{k[$1]; next} ($1 in k)' "$tmp/ref.list" -; }
e_knobs=()
[ "$study" = fake ] && e_knobs=(STUDY_ARGS="SLEEP=1")   # slow enough to be caught midway
s=$(date +%s)
job=$(submit E "${env_knobs[@]}" "${e_knobs[@]}" STUDY_OUT="$out" STUDY_RUN="$wrapped" STAGE_DIR="$tmp/stages/E")
while :; do   # cancel once a third of the heavy stages are done
  st=$(squeue -h -j "$job" -o %T 2>/dev/null || true)
  n_e=$(completed E)
  [ "$st" = RUNNING ] && [ $((n_e * 3)) -ge "$n_ref" ] && break
  case "$st" in PENDING|RUNNING|CONFIGURING) ;; *) die "E: job $job ended ($st) before it could be cancelled" ;; esac
  [ "$(date +%s)" -lt "$deadline" ] || { scancel "$job"; die "E: budget ran out before job $job did a third of its stages"; }
  sleep 0.2
done
scancel "$job"
st=$(wait_job "$job" E)
n_e=$(completed E)
[ "$st" = CANCELLED ] && ok "E: job $job cancelled after $(( $(date +%s) - s )) s, $n_e of $n_ref stages done" \
  || bad "E: job $job ended $st after scancel"
snap_e=$(known "$out")
run_job E2 COMPLETED "${env_knobs[@]}" STUDY_OUT="$out" STUDY_RUN="$wrapped" STAGE_DIR="$tmp/stages/E2"
n_e2=$(completed E2)
changed=$(comm -23 <(echo "$snap_e") <(known "$out") | wc -l)
# What E had finished is not redone, except stages that finished just as the cancel came (make
# deletes such a target and runs it again, rewriting its sidecars too); a stage killed with its
# task may still have finished its output (a tool that ends its run on SIGTERM): at most one per
# task either way. Every rewritten file must belong to a stage E2 ran (under load a stage killed
# with its task can leave a finished output that make then remakes: legitimate, and seen here).
rerun=$(comm -12 <(completed_args E) <(completed_args E2) | wc -l)
missing=$((n_ref - n_e))
stray=$(comm -23 <(echo "$snap_e") <(known "$out") | awk '{print $1}' |
        python3 -c 'import sys
out, args = sys.argv[1], open(sys.argv[2]).read().split()
outs = [a[len(out) + 1:] for a in args if a.startswith(out + "/")]
print(sum(1 for p in sys.stdin.read().split() if not any(p.startswith(o) for o in outs)))' \
        "$out" <(completed_args E2))
if [ "$stray" -eq 0 ] && [ "$n_e2" -ge 1 ] && [ "$rerun" -le "$ntasks" ] &&
   [ "$n_e2" -ge $((missing - ntasks)) ] && [ "$n_e2" -le $((missing + ntasks)) ]; then
  ok "E2: resumed after the cancel with $n_e2 of $n_ref stages ($rerun finished as the cancel came, run again); of the $(echo "$snap_e" | grep -c .) files made before it, $changed rewritten by those"
else bad "E2: $n_e2 stages run after $n_e of $n_ref ($rerun again, at most $ntasks in flight); $changed files made before the cancel rewritten, $stray of them by no stage E2 ran"; fi
compare "$out" E2

# Concurrency: in some job, two stages overlapped in time (make -j with srun --exact steps).
if python3 - "$tmp/stages" <<'EOF'
import glob, sys
jobs = {}
for f in glob.glob(sys.argv[1] + "/*/rec.*"):
    d = dict(l.rstrip("\n").split("=", 1) for l in open(f) if "=" in l)
    if "end" in d and d.get("job", "none") != "none":
        jobs.setdefault(d["job"], []).append((float(d["start"]), float(d["end"])))
ok = False
for iv in jobs.values():
    iv.sort()
    ok |= any(b[0] < a[1] for a, b in zip(iv, iv[1:]))
sys.exit(0 if ok else 1)
EOF
then ok "stages ran concurrently inside an allocation"; else bad "no two stages of a job overlapped (no parallelism)"; fi
