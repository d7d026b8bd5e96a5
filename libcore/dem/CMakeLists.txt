# DEM core: contact law, neighbour list, integrator in a deforming periodic cell, protocols.
add_library(gran_dem STATIC system.cpp compaction.cpp biaxial.cpp)
add_library(gran::dem ALIAS gran_dem)
target_link_libraries(gran_dem PUBLIC gran::geometry gran::model)
gran_warnings(gran_dem)
# `#pragma omp simd` on the hot loops (vectorisation only: no OpenMP runtime, no threads);
# sqrt without errno so it vectorises (nothing here reads errno; IEEE results unchanged)
target_compile_options(gran_dem PRIVATE -fopenmp-simd -fno-math-errno)
# The hot loops gain ~1.3x from the build machine's vector units (AVX-512 here). Results stay
# byte-identical between runs of one build; turn off for binaries shared across CPUs.
option(GRAN_DEM_NATIVE "compile the DEM engine with -march=native" ON)
if(GRAN_DEM_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native GRAN_HAS_MARCH_NATIVE)
  if(GRAN_HAS_MARCH_NATIVE)
    # keep Eigen's fixed-size alignment (hence the layout of model types) equal to the other rooms'
    target_compile_options(gran_dem PRIVATE -march=native)
    target_compile_definitions(gran_dem PRIVATE EIGEN_MAX_STATIC_ALIGN_BYTES=16 EIGEN_MAX_ALIGN_BYTES=16)
  endif()
endif()
