add_library(gran_io STATIC atomic_file.cpp h5.cpp provenance.cpp sha256.cpp)
add_library(gran::io ALIAS gran_io)
target_link_libraries(gran_io PUBLIC gran_base gran_model hdf5::hdf5 nlohmann_json::nlohmann_json)
# CGAL only for its version macro (header); no CGAL code, so no -frounding-math leak.
target_include_directories(gran_io PRIVATE ${CGAL_INCLUDE_DIRS})
gran_warnings(gran_io)
