# Builds the examples against the installed package, as tests/package/RunPackageTest.cmake does
# for its consumer: installs the vdbnoise build tree into a fresh prefix, configures examples/ as
# its own project against that prefix only, and builds it (warnings are errors). The Examples.*
# tests then run WORK_DIR/build/<example>.
#
#   cmake -DBUILD_DIR=<vdbnoise build> -DSOURCE_DIR=<examples> -DWORK_DIR=<scratch>
#         [-DBUILD_TYPE=Release] [-DEXAMPLES=a;b] [-DREQUIRED_FILES=<built files>]
#         -P BuildExamples.cmake

foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "BuildExamples.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT DEFINED BUILD_TYPE OR BUILD_TYPE STREQUAL "")
  set(BUILD_TYPE Release)
endif()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "examples: ${what} failed (${rc})\n${out}\n${err}")
  endif()
endfunction()

set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

foreach(f ${REQUIRED_FILES})
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "examples: ${f} is not built; build the project before running ctest")
  endif()
endforeach()
run_step("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")

# Configure against the prefix only: no package registry, so the build tree cannot leak in.
run_step("configuring the examples"
         ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${build}" -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
         "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
         -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON -DVDBNOISE_EXAMPLES_WERROR=ON)
file(READ "${build}/CMakeCache.txt" cache)
string(REGEX MATCH "vdbnoise_DIR:PATH=[^\n]*" found_dir "${cache}")
string(FIND "${found_dir}" "${prefix}" at)
if(NOT at GREATER -1)
  message(FATAL_ERROR "examples: not built against the installed package: ${found_dir}")
endif()
message(STATUS "examples use ${found_dir}")

run_step("building the examples" ${CMAKE_COMMAND} --build "${build}" --parallel 2)
foreach(example ${EXAMPLES})
  if(NOT EXISTS "${build}/${example}")
    message(FATAL_ERROR "examples: ${build}/${example} was not built")
  endif()
endforeach()
message(STATUS "examples built: ${EXAMPLES}")
