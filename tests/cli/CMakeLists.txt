add_executable(test_validators test_validators.cpp)
target_link_libraries(test_validators PRIVATE gran_cli Catch2::Catch2WithMain)
gran_warnings(test_validators)
catch_discover_tests(test_validators TEST_PREFIX "cli: ")
