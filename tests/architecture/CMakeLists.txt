# The house rules (rooms.txt; docs/architecture.md): which room of libcore may include which, and
# that no tool includes another tool's files. Checked on the source tree, no build needed.
add_test(NAME architecture_rooms COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_rooms.sh ${PROJECT_SOURCE_DIR})
add_test(NAME architecture_checker COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_check_rooms.sh)
set_tests_properties(architecture_rooms architecture_checker PROPERTIES LABELS architecture)
