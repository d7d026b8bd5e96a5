add_executable(biaxial-load main.cpp)
target_link_libraries(biaxial-load PRIVATE gran::formats gran::dem gran::io gran::cli)
gran_warnings(biaxial-load)
