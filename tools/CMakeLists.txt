# Each tool lives in tools/<name>/ with its own CMakeLists.txt (thin main over libcore).
file(GLOB _tool_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _tool_dirs)
foreach(t ${_tool_dirs})
  gran_skipped(${t} _skip)
  if(NOT _skip AND IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${t} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}/CMakeLists.txt)
    add_subdirectory(${t})
  endif()
endforeach()
