# libcore/picture is not among libcore/CMakeLists.txt's rooms: add it here once.
if(NOT TARGET gran_picture)
  add_subdirectory(${PROJECT_SOURCE_DIR}/libcore/picture ${CMAKE_BINARY_DIR}/libcore/picture)
endif()
add_executable(draw-assembly main.cpp)
target_link_libraries(draw-assembly PRIVATE gran::picture gran_voids_file gran::io gran::cli)
gran_warnings(draw-assembly)
