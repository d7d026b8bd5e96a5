# the entropy study driver (libcore/study: q^cs windows, box choice, boxes file) and the H^cs
# reaches-zero analysis
add_executable(test_study_driver test_study_driver.cpp test_hcs_zero.cpp test_report_loading.cpp test_report_tables.cpp
                                 test_bulk_series.cpp)
target_link_libraries(test_study_driver PRIVATE gran::study Catch2::Catch2WithMain)
gran_warnings(test_study_driver)
catch_discover_tests(test_study_driver TEST_PREFIX "study.driver.")
# The tiny study end to end (issue: study Makefile): make study SCALE=tiny on the built tools.
add_test(NAME study_tiny_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_tiny_study.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(study_tiny_end_to_end PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
# make finite-size at the tiny scale (issue 18): two sizes, the comparison table and its JSON
add_test(NAME study_finite_size_tiny
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_finite_size.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(study_finite_size_tiny PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
# study-report's tables load as numbers with one header row (issue 17), on a seconds-long run
add_test(NAME study_report_tables
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_report_tables.sh $<TARGET_FILE_DIR:study-report>)
# report.html in headless chromium (skipped when chromium or gnuplot is missing)
add_test(NAME study_report_html
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_report_html.sh $<TARGET_FILE_DIR:study-report> ${CMAKE_CURRENT_BINARY_DIR}/report_html)
set_tests_properties(study_report_html PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
