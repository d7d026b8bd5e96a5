# Entropy room: estimators on plain arrays (Eigen), no DEM types, no I/O.
add_library(gran_entropy STATIC
  common.cpp discrete.cpp knn.cpp spacing.cpp binning.cpp kde.cpp kde/fast_exp.cpp kde/dpik.cpp kde/functionals.cpp kde/plugin.cpp kde/hpi.cpp kde/density.cpp
  voronoi.cpp bootstrap.cpp estimate.cpp registry.cpp
  families/support.cpp families/plugin.cpp families/binning.cpp families/kde.cpp families/spacing.cpp
  families/voronoi.cpp families/knn.cpp)
add_library(gran::entropy ALIAS gran_entropy)
target_include_directories(gran_entropy PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
target_link_libraries(gran_entropy PUBLIC Eigen3::Eigen gran::numeric PRIVATE CGAL::CGAL)
gran_warnings(gran_entropy)
