#!/usr/bin/env bash
# The study on a Slurm cluster: one allocation of N single-CPU tasks. Inside it, make runs up to
# N recipes at once (make -j N) and every heavy recipe (generate, load, micro, entropy, ...)
# runs as its own job step on one allocated CPU (RUN="srun -n1 -c1 --exact").
#
# Submit from the repository root, after `make build` (the tools must be built, on a filesystem
# the compute nodes see). The job does not rebuild (make -o build -o deps: no compiler or apt is
# needed on the compute nodes) but a tool rebuilt since the last run still redoes what it made,
# since the binaries are prerequisites; STUDY_BUILD=1 lets the job's make run `build` itself:
#   sbatch examples/slurm/study.sbatch                                  # the #SBATCH defaults below
#   sbatch -n 32 --time=08:00:00 examples/slurm/study.sbatch            # command line wins
#   STUDY_SCALE=full STUDY_OUT=results/full sbatch -n 100 --time=02:00:00 examples/slurm/study.sbatch
#
# Sizing. Every heavy stage is one single-threaded process, hence -c 1 and -j = the number of
# tasks. The widest stage has 2 x SPECIMENS independent recipes (every specimen, dense and loose),
# so more tasks than that buy nothing (the defaults below, 4 tasks, fit the default scale:
# 2 + 2 specimens); the pooled entropy stage runs as 2 x ENTROPY_PIECES (26) recipes, one
# quantity each, merged per density; the other fan-in stages (stationarity, figures) are single
# and short. Wall time is about (core-seconds of the study) / N plus the longest
# chain of one specimen (generate -> load -> micro); `make bench` prints the core-seconds of the
# default scale and a projection for the full study: divide by N, add 30 % and round up for
# --time. Memory: one task holds one tool process on one 2D specimen; set --mem-per-cpu only if
# your site's default per CPU is too small for that. Several nodes work too (steps go wherever the allocation has a free CPU)
# as long as the repository and OUT are on a shared filesystem.
#
# Logs. Slurm writes this script's output (make's command lines, every tool's progress and errors,
# the final verdict) to the --output file below, relative to the folder you submitted from (or
# sbatch --chdir): gran-study-<jobid>.log; override with sbatch --output=logs/%x-%j.log (the
# folder must exist: Slurm does not create it). A failed stage appears there as
#   make: *** [Makefile:NN: <OUT>/loose/traj-002.h5] Error 1       (loose specimen 002, loading)
# with the tool's own error message just above it; the job then ends FAILED (scontrol show job
# <jobid>, or sacct -j <jobid> where your site keeps accounting).
#
# Resuming. Submit the same command again (same STUDY_* settings). make skips every target that
# is up to date, a specimen interrupted inside biaxial-load resumes from its checkpoint, and only
# what is missing runs. A job killed at its time limit resumes the same way. By default make keeps
# going after a failed specimen (make -k) so the rest of the allocation is not wasted; the failing
# specimen's chain and the fan-in stages are what the next submission runs.
#
# Settings (environment variables; sbatch passes your environment to the job):
#   STUDY_OUT        results folder (make OUT=; default: the Makefile's)
#   STUDY_SCALE      tiny | small | full (make SCALE=; default: the Makefile's)
#   STUDY_SPECIMENS  specimens per density (make SPECIMENS=; default: the Makefile's)
#   STUDY_ARGS       further make arguments, e.g. "BUILD=build-release"
#   STUDY_DIR        folder holding the Makefile (default: the job's folder: where you submitted
#                    from, or sbatch --chdir)
#   STUDY_MAKEFILE   another makefile (make -f)
#   STUDY_RUN        the prefix of heavy recipes (default: srun -n1 -c1 --exact)
#   STUDY_KEEP_GOING 1 (default): make -k; 0: stop at the first failure
#   STUDY_BUILD      1: let make configure and build inside the job (default 0: make -o build -o deps)
#
#SBATCH --job-name=gran-study
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=gran-study-%j.log
set -uo pipefail

# The job starts in the folder it was submitted from (or sbatch --chdir).
cd "${STUDY_DIR:-.}" || { echo "study.sbatch: cannot enter $STUDY_DIR" >&2; exit 2; }
if [ -z "${SLURM_JOB_ID:-}" ] && [ -z "${STUDY_RUN:-}" ]; then
  echo "study.sbatch: not inside a Slurm job; submit it: sbatch examples/slurm/study.sbatch" \
       "(without Slurm, run make study)" >&2
  exit 2
fi
jobs=${SLURM_NTASKS:-1}
run=${STUDY_RUN:-srun -n1 -c1 --exact}
mk=()
[ -n "${STUDY_MAKEFILE:-}" ] && mk=(-f "$STUDY_MAKEFILE")
[ "${STUDY_KEEP_GOING:-1}" = 1 ] && mk+=(-k)
[ "${STUDY_BUILD:-0}" = 1 ] || mk+=(-o build -o deps)
args=()
[ -n "${STUDY_OUT:-}" ] && args+=("OUT=$STUDY_OUT")
[ -n "${STUDY_SCALE:-}" ] && args+=("SCALE=$STUDY_SCALE")
[ -n "${STUDY_SPECIMENS:-}" ] && args+=("SPECIMENS=$STUDY_SPECIMENS")
read -r -a extra <<<"${STUDY_ARGS:-}"

echo "study.sbatch: job ${SLURM_JOB_ID:-?} on ${SLURM_JOB_NODELIST:-$(hostname -s)}, $jobs tasks, in $PWD"
echo "study.sbatch: make ${mk[*]} -j $jobs RUN=\"$run\" study ${args[*]} ${extra[*]}"
start=$(date +%s)
make "${mk[@]}" -j "$jobs" RUN="$run" study "${args[@]}" "${extra[@]}"
rc=$?
if [ $rc -eq 0 ]; then
  echo "study.sbatch: done in $(( $(date +%s) - start )) s"
else
  echo "study.sbatch: make failed (exit $rc) after $(( $(date +%s) - start )) s; the failed" \
       "targets are on the 'make: ***' lines above; fix the cause and submit again to resume"
fi
exit $rc
