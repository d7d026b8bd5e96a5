# Formats room: every on-disk format of the toolkit, one writer and one typed reader each, used by
# every tool (no tool includes another tool's files). May include base, model, io, micro, stats.
add_library(gran_formats STATIC
  micro_file.cpp samples.cpp)
add_library(gran::formats ALIAS gran_formats)
target_include_directories(gran_formats PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
target_link_libraries(gran_formats PUBLIC gran::io gran::micro gran::stats nlohmann_json::nlohmann_json)
gran_warnings(gran_formats)
