add_executable(study-report main.cpp)
target_link_libraries(study-report PRIVATE gran_cli gran::study)
gran_warnings(study-report)
