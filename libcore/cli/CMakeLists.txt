add_library(gran_cli STATIC runner.cpp progress.cpp validators.cpp)
add_library(gran::cli ALIAS gran_cli)
target_link_libraries(gran_cli PUBLIC gran_io CLI11::CLI11 nlohmann_json::nlohmann_json)
gran_warnings(gran_cli)
