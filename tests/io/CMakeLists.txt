add_executable(io_tests test_io.cpp test_outputs.cpp)
target_link_libraries(io_tests PRIVATE Threads::Threads)
target_link_libraries(io_tests PRIVATE gran_cli Catch2::Catch2WithMain)
gran_warnings(io_tests)
catch_discover_tests(io_tests TEST_PREFIX "io: " WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# A minimal tool over the shared runner, to test exit codes, --help/--version and error format.
add_executable(runner_probe runner_probe.cpp)
target_link_libraries(runner_probe PRIVATE gran::formats gran_cli)
add_test(NAME cli_runner_exit_codes
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_runner.sh $<TARGET_FILE:runner_probe>)

# Readers against corrupt files: the regressions of the fuzz targets (tests/fuzz/README.md); the
# readers are those of the formats room (micro/1, plain samples) and of topo-voids.
add_executable(reader_regression_tests test_reader_regressions.cpp)
target_link_libraries(reader_regression_tests PRIVATE gran::formats gran::micro gran::topology gran::dem
                      gran::io gran::cli gran::geometry Catch2::Catch2WithMain)
target_compile_definitions(reader_regression_tests PRIVATE TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gran_warnings(reader_regression_tests)
catch_discover_tests(reader_regression_tests TEST_PREFIX "io: ")

