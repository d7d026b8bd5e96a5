# Numeric room: the one generator, type-7 quantile, resampling draws and periodic-axis wrap shared
# by entropy, stats and dem. Standard library only.
add_library(gran_numeric STATIC rng.cpp resample.cpp)
add_library(gran::numeric ALIAS gran_numeric)
target_include_directories(gran_numeric PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
gran_warnings(gran_numeric)
