# Examples: small programs that use the INSTALLED vdbnoise package, the way a user's project does.
#
# Standalone, against any install prefix:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-examples
#   build-examples/advect_curl; build-examples/sample_into_topology .; build-examples/fire_volume .
#
# Inside the vdbnoise build (VDBNOISE_BUILD_EXAMPLES) nothing is compiled here: the test
# Examples.Build installs the build tree into a scratch prefix and builds this directory as its
# own project against it (BuildExamples.cmake, as tests/package does), and one test per example
# runs it and checks its output (label "examples").
cmake_minimum_required(VERSION 3.18)

set(VDBNOISE_EXAMPLES advect_curl sample_into_topology fire_volume)

if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  project(vdbnoise_examples LANGUAGES CXX)
  option(VDBNOISE_EXAMPLES_WERROR "Treat compiler warnings as errors" OFF)
  find_package(vdbnoise 0.1 REQUIRED CONFIG)
  foreach(example ${VDBNOISE_EXAMPLES})
    add_executable(${example} ${example}.cc)
    target_link_libraries(${example} PRIVATE vdbnoise::vdbnoise)
    target_compile_options(${example} PRIVATE -Wall -Wextra
                                              $<$<BOOL:${VDBNOISE_EXAMPLES_WERROR}>:-Werror>)
  endforeach()
  return()
endif()

# Part of the vdbnoise build: register the tests.
set(work "${CMAKE_CURRENT_BINARY_DIR}/examples-test")
add_test(NAME Examples.Build
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DWORK_DIR=${work}
                 -DBUILD_TYPE=$<IF:$<CONFIG:>,Release,$<CONFIG>>
                 "-DEXAMPLES=${VDBNOISE_EXAMPLES}" "-DREQUIRED_FILES=$<TARGET_FILE:vdbnoise>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/BuildExamples.cmake)
set_tests_properties(Examples.Build PROPERTIES FIXTURES_SETUP vdbnoise_examples LABELS examples
                                               TIMEOUT 900)

# What each example must print (it prints "<name>: OK" only when its own checks pass).
set(number "[0-9]+(\\.[0-9]+)?(e[-+][0-9]+)?")
set(expect_advect_curl
    "advect_curl: 512 particles.*mean displacement ${number}.*mean distance to the exact paths ${number}.*max \\|det - 1\\| ${number} \\(divergence-free\\).*compressible.*advect_curl: OK")
set(expect_sample_into_topology
    "sample_into_topology: sphere fog volume, [1-9][0-9]* active voxels.*max \\|grid - point evaluation\\| = ${number}.*wrote .*noisy_sphere.vdb.*sample_into_topology: OK")
set(expect_fire_volume
    "fire_volume: density: [1-9][0-9]* active voxels.*fire_volume: temperature: [1-9][0-9]* active voxels.*read back 2 grids: density \\(float, fog volume\\), temperature \\(float, fog volume\\); voxels and metadata identical.*fire_volume: OK")
foreach(example ${VDBNOISE_EXAMPLES})
  # Through cmake -E chdir: the executable exists only once Examples.Build has run.
  add_test(NAME Examples.${example}
           COMMAND ${CMAKE_COMMAND} -E chdir "${work}" "${work}/build/${example}" "${work}")
  set_tests_properties(Examples.${example} PROPERTIES
    FIXTURES_REQUIRED vdbnoise_examples LABELS examples TIMEOUT 300
    PASS_REGULAR_EXPRESSION "${expect_${example}}"
    FAIL_REGULAR_EXPRESSION "FAIL;error")
endforeach()
