add_executable(stats_tests test_stats.cpp)
target_link_libraries(stats_tests PRIVATE gran_stats Catch2::Catch2WithMain)
gran_warnings(stats_tests)
catch_discover_tests(stats_tests TEST_PREFIX "stats: ")
