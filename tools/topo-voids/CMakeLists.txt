# Voids file I/O, shared with extract-micro and draw-assembly (target gran_voids_file).
add_library(gran_voids_file STATIC voids_file.cpp)
target_include_directories(gran_voids_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gran_voids_file PUBLIC gran::topology gran::formats gran::io gran::cli)
gran_warnings(gran_voids_file)

add_executable(topo-voids main.cpp)
target_link_libraries(topo-voids PRIVATE gran_voids_file gran::topology gran::io gran::cli)
gran_warnings(topo-voids)
