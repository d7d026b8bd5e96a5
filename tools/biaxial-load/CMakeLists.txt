# Checkpoint file format (bound to input, options, version; checksummed), tested on its own.
add_library(gran_biaxial_checkpoint STATIC checkpoint.cpp)
target_include_directories(gran_biaxial_checkpoint PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gran_biaxial_checkpoint PUBLIC gran::io gran::cli nlohmann_json::nlohmann_json)
gran_warnings(gran_biaxial_checkpoint)

add_executable(biaxial-load main.cpp)
target_link_libraries(biaxial-load PRIVATE gran_biaxial_checkpoint gran::dem gran::formats gran::io gran::cli)
gran_warnings(biaxial-load)
