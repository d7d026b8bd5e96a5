# The golden test (issue 13, "Proof"): the tiny pipeline's outputs must keep their content
# (provenance aside); tests/golden/README.md says how to update the digests on an intended change.
# Downstream stages on the checked-in fixture trajectories (digests.txt), the DEM stages apart
# (digests-dem.txt), and compare.sh/canon.py's own check on altered copies.
set(_golden ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME golden_downstream COMMAND bash ${_golden}/run.sh check downstream $<TARGET_FILE_DIR:study-report>)
add_test(NAME golden_dem COMMAND bash ${_golden}/run.sh check dem $<TARGET_FILE_DIR:biaxial-load>)
add_test(NAME golden_compare COMMAND bash ${_golden}/test_compare.sh)
set_tests_properties(golden_downstream golden_dem golden_compare PROPERTIES LABELS golden TIMEOUT 300)
