add_executable(entropy-estimate main.cpp study.cpp)
target_link_libraries(entropy-estimate PRIVATE gran_cli gran_io gran_entropy gran::formats)
gran_warnings(entropy-estimate)
