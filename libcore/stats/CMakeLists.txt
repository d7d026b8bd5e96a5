add_library(gran_stats STATIC stats.cpp)
add_library(gran::stats ALIAS gran_stats)
target_include_directories(gran_stats PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
gran_warnings(gran_stats)
