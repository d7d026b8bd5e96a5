add_executable(test_dem test_contact_law.cpp test_system.cpp test_biaxial.cpp)
target_link_libraries(test_dem PRIVATE gran::dem Catch2::Catch2WithMain)
gran_warnings(test_dem)
catch_discover_tests(test_dem TEST_PREFIX "dem: ")

# Benchmark helpers (sources in tests/bench/dem_*; built here, not registered with ctest).
add_executable(dem_compaction_probe ${PROJECT_SOURCE_DIR}/tests/bench/dem_compaction_probe.cpp)
target_link_libraries(dem_compaction_probe PRIVATE gran::dem)
