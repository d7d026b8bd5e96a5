# The formats room: each format's writer and typed reader round-trip (write, read, equal), its
# layout, and a file of another schema is refused with `file: what is wrong`.
add_executable(test_formats test_checkpoint.cpp test_h5md.cpp test_json_files.cpp test_micro_file.cpp test_voids_file.cpp)
target_include_directories(test_formats PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_formats PRIVATE gran::formats gran::topology gran::micro Catch2::Catch2WithMain)
target_compile_definitions(test_formats PRIVATE TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gran_warnings(test_formats)
catch_discover_tests(test_formats TEST_PREFIX "formats." WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# The XDMF sidecars in real readers (meshio; ParaView's three XDMF readers when pvbatch is there).
add_test(NAME formats.xdmf_readers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_xdmf.sh $<TARGET_FILE_DIR:biaxial-load>)
set_tests_properties(formats.xdmf_readers PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# A LAMMPS data file recognised by content (data.NAME), its pre-settling stated.
add_test(NAME formats.lammps_input_by_content
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_lammps_input.sh $<TARGET_FILE_DIR:biaxial-load>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/assembly_dense_mu0.2.data)
