# The formats room: each format's writer and typed reader round-trip (write, read, equal), and
# a file of another schema is refused with `file: what is wrong`.
add_executable(test_formats test_micro_file.cpp)
target_include_directories(test_formats PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_formats PRIVATE gran::formats gran::topology gran::micro Catch2::Catch2WithMain)
gran_warnings(test_formats)
catch_discover_tests(test_formats TEST_PREFIX "formats.")
