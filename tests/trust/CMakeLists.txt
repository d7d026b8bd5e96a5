# Bad-input and output-safety catalogue of the tools: one ctest per tests/trust/cases_*.sh, each
# sourcing lib.sh (snapshot of its mktemp folder before/after every case, exit code, message).
if(TARGET gen-assembly AND TARGET biaxial-load AND TARGET topo-voids AND TARGET extract-micro AND
   TARGET entropy-estimate AND TARGET stationarity-test AND TARGET study-report AND TARGET draw-assembly)
  file(GLOB _cases CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cases_*.sh)
  list(SORT _cases)
  foreach(c ${_cases})
    get_filename_component(_name ${c} NAME_WE)
    string(REPLACE "cases_" "" _name ${_name})
    add_test(NAME trust.${_name} COMMAND bash ${c} $<TARGET_FILE_DIR:gen-assembly>)
  endforeach()
endif()
