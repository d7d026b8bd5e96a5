# The short cross-check against LAMMPS (issue 18): one specimen, 3 % forward and 1 % back through
# biaxial-load and LAMMPS, paired differences within the measured noise. Skipped (77) with the
# reason when lmp or python3-h5py is missing; the full comparison is `make crosscheck`.
add_test(NAME crosscheck_lammps_short
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_crosscheck.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:biaxial-load>)
# about 30 CPU-s (gen-assembly 16, LAMMPS 11); 80-100 s wall measured while 6 agents shared 2 cores
set_tests_properties(crosscheck_lammps_short PROPERTIES LABELS crosscheck SKIP_RETURN_CODE 77 TIMEOUT 900)
