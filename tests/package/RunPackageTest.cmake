# Package test: installs the vdbnoise build tree into a fresh prefix, builds tests/package
# against it and runs the consumer and the installed CLI.
#
#   cmake -DBUILD_DIR=<vdbnoise build> -DSOURCE_DIR=<tests/package> -DWORK_DIR=<scratch>
#         [-DBUILD_TYPE=Release] [-DREQUIRED_FILES=<built files>] -P RunPackageTest.cmake

set(STEP_NAME "package test")
include(${CMAKE_CURRENT_LIST_DIR}/../../cmake/InstalledPackageSteps.cmake)
set(consumer_build "${WORK_DIR}/consumer-build")

# The library and CLI are built by the normal build (building the tests builds them too).
install_build_into_prefix()
foreach(f include/vdbnoise/core.h include/vdbnoise/vdbnoise.h include/vdbnoise/vdb/Io.h include/vdbnoise/vdb/VdbFile.h include/vdbnoise/vdb/Slice.h
          include/vdbnoise/version.h bin/vdbnoise)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "package test: ${f} was not installed into ${prefix}")
  endif()
endforeach()
file(GLOB_RECURSE config_files "${prefix}/*/vdbnoiseConfig.cmake" "${prefix}/*/vdbnoiseConfigVersion.cmake"
     "${prefix}/*/vdbnoiseTargets.cmake")
list(LENGTH config_files n_config)
if(n_config LESS 3)
  message(FATAL_ERROR "package test: config files missing under ${prefix}: ${config_files}")
endif()
message(STATUS "installed into ${prefix}: ${config_files}")

configure_against_prefix("${consumer_build}")

run_step("building the consumer" ${CMAKE_COMMAND} --build "${consumer_build}")

# vdbnoise::core alone: it runs, and neither its compile nor its link line names OpenVDB.
run_step("running the core consumer" "${consumer_build}/consumer_core")
message(STATUS "${step_output}")
if(NOT step_output MATCHES "core consumer: vdbnoise [0-9.]+ perlin 0.13691995878400012")
  message(FATAL_ERROR "package test: unexpected core consumer output: ${step_output}")
endif()
foreach(f link.txt flags.make)
  file(READ "${consumer_build}/CMakeFiles/consumer_core.dir/${f}" line)
  if(line MATCHES "[Oo]pen[Vv][Dd][Bb]")
    message(FATAL_ERROR "package test: vdbnoise::core brings OpenVDB into ${f}: ${line}")
  endif()
endforeach()
run_step("running the consumer" "${consumer_build}/consumer" "${WORK_DIR}/consumer.vdb")
message(STATUS "${step_output}")
if(NOT step_output MATCHES "consumer: vdbnoise [0-9]+\\.[0-9]+\\.[0-9]+ .*wrote ([0-9]+) active voxels, read back 1 grid 'density' with ([0-9]+) active voxels")
  message(FATAL_ERROR "package test: unexpected consumer output: ${step_output}")
endif()
if(NOT CMAKE_MATCH_1 EQUAL CMAKE_MATCH_2 OR CMAKE_MATCH_1 EQUAL 0)
  message(FATAL_ERROR "package test: wrote ${CMAKE_MATCH_1} voxels but read ${CMAKE_MATCH_2}")
endif()

# The installed CLI runs from the prefix and reads the consumer's file.
run_step("running the installed CLI" "${prefix}/bin/vdbnoise" info "${WORK_DIR}/consumer.vdb")
message(STATUS "installed vdbnoise info:\n${step_output}")
if(NOT step_output MATCHES "density: float, fog volume")
  message(FATAL_ERROR "package test: unexpected output of the installed CLI: ${step_output}")
endif()
message(STATUS "package test passed")
