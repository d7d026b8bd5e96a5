# Unit tests of the entropy room (analytic cases, hard cases) and the entropy-estimate tool.
add_executable(test_entropy
  test_discrete.cpp test_knn.cpp test_spacing.cpp test_binning.cpp test_kde.cpp test_voronoi.cpp
  test_bootstrap.cpp test_hard_cases.cpp test_estimate.cpp)
target_link_libraries(test_entropy PRIVATE gran::entropy Catch2::Catch2WithMain)
gran_warnings(test_entropy)
catch_discover_tests(test_entropy TEST_PREFIX "entropy.")

# Benchmark drivers (not tests; run by tests/bench/entropy_bench.sh).
add_executable(entropy_voronoi_constants ${PROJECT_SOURCE_DIR}/tests/bench/entropy_voronoi_constants.cpp)
target_link_libraries(entropy_voronoi_constants PRIVATE gran::entropy)

add_test(NAME entropy.tool COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_tool.sh $<TARGET_FILE:entropy-estimate>)
# the fanned-out study: split-and-merge equals one process; pieces that do not fit are refused
add_test(NAME entropy.fanout COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_fanout.sh $<TARGET_FILE:entropy-estimate>)
add_executable(entropy_bench_run ${PROJECT_SOURCE_DIR}/tests/bench/entropy_bench_run.cpp)
target_link_libraries(entropy_bench_run PRIVATE gran::entropy)
add_executable(voronoi_kl_map ${PROJECT_SOURCE_DIR}/tests/bench/voronoi_kl_map.cpp)
target_link_libraries(voronoi_kl_map PRIVATE gran::entropy)
add_executable(ci_coverage ${PROJECT_SOURCE_DIR}/tests/bench/ci_coverage.cpp)
target_link_libraries(ci_coverage PRIVATE gran::entropy)
