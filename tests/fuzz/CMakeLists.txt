# libFuzzer targets of the readers (tests/fuzz/README.md); only in a GRAN_FUZZ build (clang),
# never part of `make test`. Built and run by tests/fuzz/run.sh (`make fuzz`).
if(NOT GRAN_FUZZ)
  return()
endif()
set(_tools ${PROJECT_SOURCE_DIR}/tools)
function(gran_fuzz_target name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${_tools}/entropy-estimate ${_tools}/extract-micro ${_tools}/study-report)
  gran_warnings(${name})
endfunction()

gran_fuzz_target(fuzz_h5md)
target_link_libraries(fuzz_h5md PRIVATE gran::io gran::micro gran::topology gran::geometry)
gran_fuzz_target(fuzz_voids)
target_link_libraries(fuzz_voids PRIVATE gran_voids_file gran::micro gran::io)
gran_fuzz_target(fuzz_micro ${_tools}/extract-micro/micro_file.cpp ${_tools}/entropy-estimate/samples_io.cpp
                 ${_tools}/study-report/report.cpp)
target_link_libraries(fuzz_micro PRIVATE gran::micro gran::topology gran::io gran::cli gran::entropy gran::stats gran::geometry)
gran_fuzz_target(fuzz_text ${_tools}/entropy-estimate/samples_io.cpp)
target_link_libraries(fuzz_text PRIVATE gran::io gran::cli gran::entropy)
gran_fuzz_target(fuzz_checkpoint)
target_link_libraries(fuzz_checkpoint PRIVATE gran::dem hdf5::hdf5)
