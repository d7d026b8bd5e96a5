# Periodic cell geometry: minimum image, wrapping, bulk measures (stress, coordination, fabric).
add_library(gran_geometry STATIC periodic.cpp bulk.cpp)
add_library(gran::geometry ALIAS gran_geometry)
target_link_libraries(gran_geometry PUBLIC gran::model)
gran_warnings(gran_geometry)
