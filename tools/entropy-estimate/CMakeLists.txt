add_executable(entropy-estimate main.cpp)
target_link_libraries(entropy-estimate PRIVATE gran_cli gran::study)
gran_warnings(entropy-estimate)
