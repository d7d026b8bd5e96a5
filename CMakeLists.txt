# granular-entropy toolkit: one core library (libcore/<room>), small tools (tools/<name>), tests.
cmake_minimum_required(VERSION 3.18)
project(granular_toolkit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Bookworm trap: CTest before CGAL (CGAL's config switches BUILD_TESTING off).
include(CTest)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)          # CMake's FindHDF5: Debian ships no HDF5 config
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(CGAL REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(Threads REQUIRED)
find_package(HWY 1.0 REQUIRED)                   # Highway: SIMD with run-time dispatch (dem pair pass)

# Warnings on for our own code only (a helper function, so third-party headers stay quiet).
function(gran_warnings target)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local)
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  endif()
endfunction()

# Version string baked in at configure time: git describe, or the project version outside git.
execute_process(COMMAND git describe --tags --always --dirty
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE GRAN_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE _git_rc)
if(NOT _git_rc EQUAL 0 OR GRAN_GIT_DESCRIBE STREQUAL "")
  set(GRAN_GIT_DESCRIBE "${PROJECT_VERSION}")
endif()

# Developer aid while rooms are under construction: skip directories whose name matches a regex
# (e.g. -DGRAN_SKIP="entropy|dem"). Empty by default: everything builds.
set(GRAN_SKIP "" CACHE STRING "regex of libcore/tools/tests directories to skip (development only)")
function(gran_skipped name out)
  if(NOT GRAN_SKIP STREQUAL "" AND name MATCHES "${GRAN_SKIP}")
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()

# Sanitizer build of the whole suite (`make check-sanitize`, its own build directory): ASan +
# UBSan on every target, a finding aborts (no recovery) and exits 86 (cmake/sanitizer_defaults.cpp).
option(GRAN_SANITIZE "build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(GRAN_SANITIZE)
  set(GRAN_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${GRAN_SANITIZE_FLAGS})
  add_link_options(${GRAN_SANITIZE_FLAGS})
  add_library(gran_sanitizer_defaults OBJECT cmake/sanitizer_defaults.cpp)
  link_libraries(gran_sanitizer_defaults)
endif()
# Fuzz build of the readers (tests/fuzz, `make fuzz`, clang's libFuzzer): every library is
# instrumented for coverage, ASan and UBSan; the fuzz targets link the libFuzzer driver.
option(GRAN_FUZZ "build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(GRAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRAN_FUZZ needs clang (libFuzzer): CXX=clang++-14 CC=clang-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(libcore)
add_subdirectory(tools)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
