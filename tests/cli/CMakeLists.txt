add_executable(test_validators test_validators.cpp)
target_link_libraries(test_validators PRIVATE gran_cli Catch2::Catch2WithMain)
gran_warnings(test_validators)
catch_discover_tests(test_validators TEST_PREFIX "cli: ")

# The progress meter: formatting, ETA and throttling on a fake clock; then real tools' stderr.
add_executable(test_progress test_progress.cpp)
target_link_libraries(test_progress PRIVATE gran_cli Catch2::Catch2WithMain)
gran_warnings(test_progress)
catch_discover_tests(test_progress TEST_PREFIX "cli: ")
add_test(NAME cli_progress_tools
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_progress.sh $<TARGET_FILE_DIR:gen-assembly>
                 ${PROJECT_SOURCE_DIR}/tests/golden/fixture/dense)
set_tests_properties(cli_progress_tools PROPERTIES TIMEOUT 120)
