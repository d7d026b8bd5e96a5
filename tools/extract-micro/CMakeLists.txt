add_executable(extract-micro main.cpp)
target_link_libraries(extract-micro PRIVATE gran::formats gran::micro gran::io gran::cli)
gran_warnings(extract-micro)
