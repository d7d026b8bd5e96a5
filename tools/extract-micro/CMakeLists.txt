add_executable(extract-micro main.cpp micro_file.cpp)
target_link_libraries(extract-micro PRIVATE gran_voids_file gran::micro gran::io gran::cli)
gran_warnings(extract-micro)
