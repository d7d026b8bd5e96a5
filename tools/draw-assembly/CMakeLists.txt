add_executable(draw-assembly main.cpp)
target_link_libraries(draw-assembly PRIVATE gran::picture gran::formats gran::io gran::cli)
gran_warnings(draw-assembly)
