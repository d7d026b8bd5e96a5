add_executable(test_topology test_topology.cpp)
target_link_libraries(test_topology PRIVATE gran::topology gran::geometry Catch2::Catch2WithMain)
gran_warnings(test_topology)
catch_discover_tests(test_topology TEST_PREFIX "topology.")
