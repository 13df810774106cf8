# Builds the examples against the installed package, as tests/package/RunPackageTest.cmake does
# for its consumer: installs the vdbnoise build tree into a fresh prefix, configures examples/ as
# its own project against that prefix only, and builds it (warnings are errors). The Examples.*
# tests then run WORK_DIR/build/<example>.
#
#   cmake -DBUILD_DIR=<vdbnoise build> -DSOURCE_DIR=<examples> -DWORK_DIR=<scratch>
#         [-DBUILD_TYPE=Release] [-DEXAMPLES=a;b] [-DREQUIRED_FILES=<built files>]
#         -P BuildExamples.cmake

set(STEP_NAME "examples")
include(${CMAKE_CURRENT_LIST_DIR}/../cmake/InstalledPackageSteps.cmake)
set(build "${WORK_DIR}/build")
install_build_into_prefix()
configure_against_prefix("${build}" -DVDBNOISE_EXAMPLES_WERROR=ON)

run_step("building the examples" ${CMAKE_COMMAND} --build "${build}" --parallel 2)
foreach(example ${EXAMPLES})
  if(NOT EXISTS "${build}/${example}")
    message(FATAL_ERROR "examples: ${build}/${example} was not built")
  endif()
endforeach()
message(STATUS "examples built: ${EXAMPLES}")
