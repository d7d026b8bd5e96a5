add_library(gran_model INTERFACE)
add_library(gran::model ALIAS gran_model)
target_include_directories(gran_model INTERFACE ${PROJECT_SOURCE_DIR}/libcore)
target_link_libraries(gran_model INTERFACE Eigen3::Eigen)
