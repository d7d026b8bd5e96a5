# The tiny study end to end (issue: study Makefile): make study SCALE=tiny on the built tools.
add_test(NAME study_tiny_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_tiny_study.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(study_tiny_end_to_end PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
