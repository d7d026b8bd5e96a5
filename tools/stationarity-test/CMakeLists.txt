add_executable(stationarity-test main.cpp)
target_link_libraries(stationarity-test PRIVATE gran_cli gran::study)
gran_warnings(stationarity-test)
