add_library(gran_io STATIC atomic_file.cpp h5.cpp provenance.cpp sha256.cpp)
add_library(gran::io ALIAS gran_io)
target_link_libraries(gran_io PUBLIC gran_base hdf5::hdf5 nlohmann_json::nlohmann_json)
# CGAL and Eigen only for their version macros (headers, provenance); no CGAL code, so no
# -frounding-math leak. io stores no value types of model: the formats room does.
target_include_directories(gran_io PRIVATE ${CGAL_INCLUDE_DIRS})
target_link_libraries(gran_io PRIVATE Eigen3::Eigen)
gran_warnings(gran_io)
