# Picture room: SVG of an assembly frame (disks, contact network, force chains, voids).

add_library(gran_picture STATIC picture.cpp)
add_library(gran::picture ALIAS gran_picture)
target_include_directories(gran_picture PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
target_link_libraries(gran_picture PUBLIC gran::model gran::topology)
gran_warnings(gran_picture)
