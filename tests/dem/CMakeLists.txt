add_executable(test_dem test_contact_law.cpp test_system.cpp test_biaxial.cpp test_fire.cpp)
target_link_libraries(test_dem PRIVATE gran::dem gran::numeric Catch2::Catch2WithMain)
gran_warnings(test_dem)
catch_discover_tests(test_dem TEST_PREFIX "dem: ")

# Benchmark helpers (sources in tests/bench/dem_*; built here, not registered with ctest).
add_executable(dem_compaction_probe ${PROJECT_SOURCE_DIR}/tests/bench/dem_compaction_probe.cpp)
target_link_libraries(dem_compaction_probe PRIVATE gran::dem)

# Shell tests of the tools
add_test(NAME dem_gen_assembly_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gen_assembly_cli.sh
         $<TARGET_FILE:gen-assembly> $<TARGET_FILE:biaxial-load>)
add_test(NAME dem_biaxial_load_kill_resume COMMAND bash
         ${CMAKE_CURRENT_SOURCE_DIR}/biaxial_resume.sh $<TARGET_FILE:gen-assembly> $<TARGET_FILE:biaxial-load>)
add_executable(dem_throughput ${PROJECT_SOURCE_DIR}/tests/bench/dem_throughput.cpp)
target_link_libraries(dem_throughput PRIVATE gran::dem gran::formats gran::io)
add_executable(dem_series_stats ${PROJECT_SOURCE_DIR}/tests/bench/dem_series_stats.cpp)
target_link_libraries(dem_series_stats PRIVATE gran::formats gran::io)
add_test(NAME dem_biaxial_checkpoint_binding COMMAND bash
         ${CMAKE_CURRENT_SOURCE_DIR}/biaxial_checkpoint_binding.sh $<TARGET_FILE:gen-assembly> $<TARGET_FILE:biaxial-load>)
add_test(NAME dem_biaxial_kill_storm COMMAND bash
         ${CMAKE_CURRENT_SOURCE_DIR}/biaxial_kill_storm.sh $<TARGET_FILE:gen-assembly> $<TARGET_FILE:biaxial-load>)
