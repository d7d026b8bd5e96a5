add_executable(test_micro test_micro.cpp)
target_link_libraries(test_micro PRIVATE gran::micro gran::topology gran::geometry Catch2::Catch2WithMain)
gran_warnings(test_micro)
catch_discover_tests(test_micro TEST_PREFIX "micro.")
