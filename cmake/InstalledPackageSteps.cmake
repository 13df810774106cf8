# Steps shared by the cmake -P scripts that build a project against an installed copy of this
# build (tests/package/RunPackageTest.cmake, examples/BuildExamples.cmake).
#
#   set(STEP_NAME "package test")   # prefix of every message
#   include(.../cmake/InstalledPackageSteps.cmake)
#   install_build_into_prefix()      # checks -DBUILD_DIR/SOURCE_DIR/WORK_DIR, sets `prefix`
#   configure_against_prefix(<build dir> [cmake args...])
#   run_step("what" <command...>)    # fails with its output; sets step_output

foreach(var BUILD_DIR SOURCE_DIR WORK_DIR STEP_NAME)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "${CMAKE_SCRIPT_MODE_FILE}: -D${var}=... is required")
  endif()
endforeach()
if(NOT DEFINED BUILD_TYPE OR BUILD_TYPE STREQUAL "")
  set(BUILD_TYPE Release)
endif()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${STEP_NAME}: ${what} failed (${rc})\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

# Empties WORK_DIR and installs BUILD_DIR into WORK_DIR/prefix (`prefix` in the caller), after
# checking that REQUIRED_FILES (the built library, CLI) exist.
macro(install_build_into_prefix)
  set(prefix "${WORK_DIR}/prefix")
  file(REMOVE_RECURSE "${WORK_DIR}")
  file(MAKE_DIRECTORY "${WORK_DIR}")
  foreach(f ${REQUIRED_FILES})
    if(NOT EXISTS "${f}")
      message(FATAL_ERROR "${STEP_NAME}: ${f} is not built; build the project before running ctest")
    endif()
  endforeach()
  run_step("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
endmacro()

# Configures SOURCE_DIR into build_dir against the prefix only (no package registry, so the
# build tree cannot leak in) and checks that vdbnoise was found there.
function(configure_against_prefix build_dir)
  run_step("configuring ${SOURCE_DIR}"
           ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${build_dir}" -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
           "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
           -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON ${ARGN})
  file(READ "${build_dir}/CMakeCache.txt" cache)
  string(REGEX MATCH "vdbnoise_DIR:PATH=[^\n]*" found_dir "${cache}")
  string(FIND "${found_dir}" "${prefix}" at)
  if(NOT at GREATER -1)
    message(FATAL_ERROR "${STEP_NAME}: not built against the installed package: ${found_dir}")
  endif()
  message(STATUS "${STEP_NAME}: uses ${found_dir}")
endfunction()
