# Unit tests (Catch2, one directory per room) and shell tests of the tools (tests/shell).
include(Catch)
file(GLOB _test_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _test_dirs)
foreach(t ${_test_dirs})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${t} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}/CMakeLists.txt)
    add_subdirectory(${t})
  endif()
endforeach()
