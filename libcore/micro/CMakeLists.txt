# Micro room: the twenty micro quantities, bulk measures and identities (study.md section 4).
add_library(gran_micro STATIC micro.cpp)
add_library(gran::micro ALIAS gran_micro)
target_include_directories(gran_micro PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
target_link_libraries(gran_micro PUBLIC gran::model gran::topology gran::geometry)
gran_warnings(gran_micro)
