# Topology room: rattlers, particle graph, rotation system, faces (voids), journal.
add_library(gran_topology STATIC topology.cpp)
add_library(gran::topology ALIAS gran_topology)
target_include_directories(gran_topology PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
target_link_libraries(gran_topology PUBLIC gran::model PRIVATE CGAL::CGAL)
gran_warnings(gran_topology)
