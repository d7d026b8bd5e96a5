add_executable(gen-assembly main.cpp)
target_link_libraries(gen-assembly PRIVATE gran::dem gran::formats gran::io gran::cli)
gran_warnings(gen-assembly)
