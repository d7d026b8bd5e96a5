# DEM core: contact law, neighbour list, integrator in a deforming periodic cell, protocols.
add_library(gran_dem STATIC system.cpp neighbour_list.cpp pair_force.cpp integrator.cpp observation.cpp restart.cpp fire.cpp compaction.cpp biaxial.cpp)
add_library(gran::dem ALIAS gran_dem)
target_link_libraries(gran_dem PUBLIC gran::geometry gran::model PRIVATE hwy::hwy gran::numeric)
gran_warnings(gran_dem)
# sqrt without errno, one instruction (nothing here reads errno; IEEE results unchanged).
# No FMA contraction: the pair pass gives the same bits on every SIMD target and in the scalar
# pass (pair_force.hpp) only if a * b + c is rounded twice everywhere. The instruction set is
# picked at run time by Highway (pair_force.cpp), so there is no -march=native: one binary runs on
# any x86-64 node.
target_compile_options(gran_dem PRIVATE -fno-math-errno -ffp-contract=off)
