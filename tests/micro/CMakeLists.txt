add_executable(test_micro test_micro.cpp test_jammed.cpp test_contact_rates.cpp)
target_link_libraries(test_micro PRIVATE gran::micro gran::topology gran::geometry Catch2::Catch2WithMain)
gran_warnings(test_micro)
catch_discover_tests(test_micro TEST_PREFIX "micro.")

# Test helper writing hand-made trajectories for the shell tests of the tools.
add_executable(micro_make_trajectory make_trajectory.cpp)
target_link_libraries(micro_make_trajectory PRIVATE gran::formats gran::io gran::geometry)
gran_warnings(micro_make_trajectory)

add_test(NAME micro.tools_shell
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools.sh $<TARGET_FILE:micro_make_trajectory>
                 $<TARGET_FILE:topo-voids> $<TARGET_FILE:extract-micro> $<TARGET_FILE:draw-assembly>)

add_executable(test_picture test_picture.cpp)
target_link_libraries(test_picture PRIVATE gran::picture gran::topology gran::geometry Catch2::Catch2WithMain)
gran_warnings(test_picture)
catch_discover_tests(test_picture TEST_PREFIX "micro.")

# Benchmark helper (not a test; run by tests/bench/micro_bench.sh).
add_executable(micro_bench ${PROJECT_SOURCE_DIR}/tests/bench/micro_bench.cpp)
target_link_libraries(micro_bench PRIVATE gran::micro gran::topology gran::geometry gran::formats gran::io)
gran_warnings(micro_bench)

# End to end on real DEM output (only when the DEM tools are part of the build).
if(TARGET gen-assembly AND TARGET biaxial-load)
  add_test(NAME micro.dem_pipeline
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dem_pipeline.sh $<TARGET_FILE:gen-assembly>
                   $<TARGET_FILE:biaxial-load> $<TARGET_FILE:topo-voids> $<TARGET_FILE:extract-micro>
                   $<TARGET_FILE:draw-assembly>)
endif()
