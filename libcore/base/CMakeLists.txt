# base: errors and the version, the ground every other room may stand on (includes nothing of ours).
add_library(gran_base STATIC version.cpp)
add_library(gran::base ALIAS gran_base)
target_compile_definitions(gran_base PRIVATE GRAN_VERSION="${GRAN_GIT_DESCRIBE}")
target_include_directories(gran_base PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
gran_warnings(gran_base)
