add_executable(stationarity-test main.cpp)
target_link_libraries(stationarity-test PRIVATE gran_cli gran::formats gran::geometry gran_stats)
gran_warnings(stationarity-test)
