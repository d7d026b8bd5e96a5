# slurm_cluster_path (issue #6): the study under a real single-node Slurm, submitted with
# examples/slurm/study.sbatch; skipped (exit 77) where it cannot run (not root, not Debian, no apt).
# GRAN_SLURM_STUDY=fake runs the stand-in tests/slurm/fake-study.mk (same Makefile interface);
# real runs the repository's `make study SCALE=tiny` with the tools of this build.
set(GRAN_SLURM_STUDY "real" CACHE STRING "study the Slurm test submits: fake (stand-in) or real (make study SCALE=tiny)")
set_property(CACHE GRAN_SLURM_STUDY PROPERTY STRINGS fake real)
set(GRAN_SLURM_STUDY_ARGS "" CACHE STRING "real mode: more make arguments for the study (e.g. ESTIMATORS=plugin)")
# entropy-estimate writes wall times (time_s) only with --timings, so nothing needs dropping by default
set(GRAN_SLURM_DROP_KEYS "" CACHE STRING "JSON keys (comma-separated, any depth) left out of the output comparison")
add_test(NAME slurm_cluster_path
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm.sh --study ${GRAN_SLURM_STUDY}
                 --src ${CMAKE_SOURCE_DIR} --build ${CMAKE_BINARY_DIR})
# The script keeps its own budget (SLURM_TEST_BUDGET, 780 s) below this timeout, so it always
# stops its daemons itself; a watchdog covers a kill by ctest.
set_tests_properties(slurm_cluster_path PROPERTIES
  TIMEOUT 900 SKIP_RETURN_CODE 77 LABELS "slurm;cluster"
  ENVIRONMENT "SLURM_TEST_BUDGET=780;SLURM_TEST_STUDY_ARGS=${GRAN_SLURM_STUDY_ARGS};SLURM_TEST_DROP_KEYS=${GRAN_SLURM_DROP_KEYS}")
