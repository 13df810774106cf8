cmake_minimum_required(VERSION 3.18)
project(vdbnoise VERSION 0.1.0 LANGUAGES CXX)

set(VDBNOISE_IS_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(VDBNOISE_IS_TOP_LEVEL ON)
endif()

option(VDBNOISE_BUILD_CLI "Build the vdbnoise command-line tool" ${VDBNOISE_IS_TOP_LEVEL})
option(VDBNOISE_BUILD_TESTS "Build the unit and end-to-end tests" ${VDBNOISE_IS_TOP_LEVEL})
option(VDBNOISE_BUILD_EXAMPLES "Build the examples" ${VDBNOISE_IS_TOP_LEVEL})
option(VDBNOISE_BUILD_BENCH "Build the benchmarks" ${VDBNOISE_IS_TOP_LEVEL})
option(VDBNOISE_BUILD_PYTHON "Build the Python module (pybind11) into build/python" ${VDBNOISE_IS_TOP_LEVEL})
option(VDBNOISE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VDBNOISE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only; implies VDBNOISE_SANITIZE)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

# Warnings for our own targets; exact IEEE arithmetic (no FMA contraction, never fast-math) so the
# double kernels reproduce pbrt bit for bit and every SIMD path gives the same bits.
add_library(vdbnoise_options INTERFACE)
target_compile_options(vdbnoise_options INTERFACE -Wall -Wextra -ffp-contract=off)
if(VDBNOISE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VDBNOISE_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  set(VDBNOISE_SANITIZE ON)
  # Coverage instrumentation for everything the fuzzers reach; the fuzz targets link libFuzzer.
  target_compile_options(vdbnoise_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(VDBNOISE_SANITIZE)
  # Every report is fatal (UBSan included), with frames for readable stacks.
  target_compile_options(vdbnoise_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                    -fno-sanitize-recover=all)
  target_link_options(vdbnoise_options INTERFACE -fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # Third-party headers UBSan must not instrument (each entry explained in the file).
    target_compile_options(vdbnoise_options INTERFACE
                           -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/cmake/sanitizer-ignorelist.txt)
  endif()
endif()

include(GNUInstallDirs)
add_subdirectory(lib)

if(VDBNOISE_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(VDBNOISE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VDBNOISE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VDBNOISE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(VDBNOISE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(VDBNOISE_BUILD_EXAMPLES)
  # Only registers tests: they build examples/ against an installed copy of this build.
  enable_testing()
  add_subdirectory(examples)
endif()
