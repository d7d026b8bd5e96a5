# Study room: what the study's tools compute over the formats (study.md sections 5-7): the bulk
# series of the trajectories, the entropy study driver (selection, frames, q^cs windows,
# pooling, boxes), the strain at which H^cs reaches zero, the report's tables and Markdown. May include formats, entropy, stats,
# micro, io, geometry, base.
add_library(gran_study STATIC bulk_series.cpp hcs_zero.cpp qcs_windows.cpp boxes.cpp entropy_study.cpp entropy_pieces.cpp
  report_tables.cpp report_markdown.cpp)
add_library(gran::study ALIAS gran_study)
target_include_directories(gran_study PUBLIC ${PROJECT_SOURCE_DIR}/libcore)
target_link_libraries(gran_study PUBLIC gran::formats gran::entropy gran::stats gran::micro gran::geometry gran::io)
gran_warnings(gran_study)
