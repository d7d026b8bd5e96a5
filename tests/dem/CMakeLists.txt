add_executable(test_dem test_contact_law.cpp test_system.cpp)
target_link_libraries(test_dem PRIVATE gran::dem Catch2::Catch2WithMain)
gran_warnings(test_dem)
catch_discover_tests(test_dem TEST_PREFIX "dem: ")
