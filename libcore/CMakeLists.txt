# One static library per room; rooms depend only on the rooms below them:
#   base (errors, version) under everything;  numeric (rng, quantile, resampling, periodic axis) under entropy, stats, dem;  model <- geometry <- dem, topology <- micro, picture ;  entropy, stats (arrays only) ;  io <- cli
#   formats (every on-disk format: H5MD, LAMMPS data, voids/1, micro/1, plain samples, checkpoint, JSON outputs) over io and the rooms whose values it stores
#   study (the study drivers) over formats, entropy, stats
# Each room's own CMakeLists.txt defines target gran_<room> and alias gran::<room>.
foreach(room base numeric model geometry io cli dem topology micro picture entropy stats formats study)
  gran_skipped(${room} _skip)
  if(NOT _skip AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/CMakeLists.txt)
    add_subdirectory(${room})
  endif()
endforeach()
