# DEM core: contact law, neighbour list, integrator in a deforming periodic cell, protocols.
add_library(gran_dem STATIC system.cpp compaction.cpp biaxial.cpp)
add_library(gran::dem ALIAS gran_dem)
target_link_libraries(gran_dem PUBLIC gran::geometry gran::model)
gran_warnings(gran_dem)
