# Unit tests of the numeric room (generator, quantile, resampling draws, periodic axis).
add_executable(test_numeric test_numeric.cpp)
target_link_libraries(test_numeric PRIVATE gran::numeric Catch2::Catch2WithMain)
gran_warnings(test_numeric)
catch_discover_tests(test_numeric TEST_PREFIX "numeric: ")
