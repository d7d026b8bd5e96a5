add_executable(test_geometry test_periodic.cpp test_bulk.cpp)
target_link_libraries(test_geometry PRIVATE gran::geometry Catch2::Catch2WithMain)
gran_warnings(test_geometry)
catch_discover_tests(test_geometry TEST_PREFIX "geometry: ")
