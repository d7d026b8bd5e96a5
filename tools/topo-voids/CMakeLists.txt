add_executable(topo-voids main.cpp)
target_link_libraries(topo-voids PRIVATE gran::formats gran::topology gran::io gran::cli)
gran_warnings(topo-voids)
