# Formats room: every on-disk format of the toolkit, one writer and one typed reader each, used by
# every tool (no tool includes another tool's files). Stands on io (HDF5 wrapper, atomic files,
# checksums) and the value types of the rooms whose results it stores (model, dem, topology, micro,
# stats, the entropy room's Axis of a boxes file).
add_library(gran_formats STATIC
  boxes_file.cpp checkpoint.cpp entropy_file.cpp h5md.cpp lammps_data.cpp micro_file.cpp samples.cpp
  stationarity_file.cpp tool_json.cpp voids_file.cpp)
add_library(gran::formats ALIAS gran_formats)
target_include_directories(gran_formats PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
target_link_libraries(gran_formats PUBLIC gran::io gran::model gran::dem gran::topology gran::micro gran::stats gran::entropy
                      nlohmann_json::nlohmann_json)
gran_warnings(gran_formats)
