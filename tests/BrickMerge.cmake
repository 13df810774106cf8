# Bricks through the CLI: for each case, `--brick K/N` for every K, then `vdbnoise merge`, gives
# the same grids (topology and bits, by vdb_digest) as the single-process run; and the bad brick
# arguments fail with one line and no file.
#
#   cmake -DCLI=<vdbnoise> -DDIGEST=<vdb_digest> -DWORK_DIR=<scratch> -P BrickMerge.cmake

foreach(var CLI DIGEST WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "BrickMerge.cmake: -D${var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "brick merge: '${ARGN}' failed (${rc}): ${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# A scene file takes --brick on `run` as the volume commands do.
file(WRITE "${WORK_DIR}/scene.json"
     "{\"command\": \"cloud\", \"res\": 300, \"cloud\": {\"seed\": 2, \"shape\": \"sphere\"}}")
# NAME|N|ARGUMENTS
set(cases
  "scene3|3|run ${WORK_DIR}/scene.json"
  "cloud|2|cloud --res 96"
  "cloud7|7|cloud --res 160 --seed 4"
  "cloud16|16|cloud --res 200"
  "cloud1|1|cloud --res 64 --shape sphere"
  "fbm|2|field --noise fbm --res 160"
  "fbm16|16|field --noise fbm --res 300"
  "worley|7|field --noise worley --res 140"
  "marble|2|marble --res 150"
  "cloudlod|3|cloud --res 96 --lod 0-2"
  "scape1|1|cloudscape --res 192"
  "scape2|2|cloudscape --res 256 --seed 3"
  "scape7|7|cloudscape --res 256 --coverage 0.7"
  "scape16|16|cloudscape --res 320 --extent 3000,1500,500")
foreach(case ${cases})
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 n)
  list(GET parts 2 args)
  separate_arguments(args UNIX_COMMAND "${args}")
  run("${CLI}" ${args} --quiet -o "${WORK_DIR}/${name}_full.vdb")
  run("${DIGEST}" "${WORK_DIR}/${name}_full.vdb")
  set(full "${run_output}")
  set(brick_files "")
  math(EXPR last "${n} - 1")
  foreach(k RANGE ${last})
    run("${CLI}" ${args} --quiet --brick ${k}/${n} -o "${WORK_DIR}/${name}_${k}.vdb")
    list(APPEND brick_files "${WORK_DIR}/${name}_${k}.vdb")
  endforeach()
  list(REVERSE brick_files)  # any order
  run("${CLI}" merge ${brick_files} -o "${WORK_DIR}/${name}_merged.vdb")
  run("${DIGEST}" "${WORK_DIR}/${name}_merged.vdb")
  if(NOT run_output STREQUAL full)
    message(FATAL_ERROR "brick merge: ${name} with ${n} bricks differs:\n${run_output}\nvs one process:\n${full}")
  endif()
  message(STATUS "same: ${name}, ${n} bricks: ${full}")
endforeach()

# A NanoVDB output through merge: the same bytes as the single process's .nvdb.
set(parts "")
foreach(k RANGE 6)
  list(APPEND parts "${WORK_DIR}/cloud7_${k}.vdb")
endforeach()
run("${CLI}" merge ${parts} -o "${WORK_DIR}/cloud7_merged.nvdb")
run("${CLI}" cloud --res 160 --seed 4 --quiet -o "${WORK_DIR}/cloud7_full.nvdb")
file(SHA256 "${WORK_DIR}/cloud7_merged.nvdb" merged_hash)
file(SHA256 "${WORK_DIR}/cloud7_full.nvdb" full_hash)
if(NOT merged_hash STREQUAL full_hash)
  message(FATAL_ERROR "brick merge: the merged .nvdb differs from the single-process .nvdb")
endif()
message(STATUS "same: cloud7 merged to .nvdb, byte for byte")

# Bad brick arguments: one line, exit 1, no output file.
foreach(bad "4/4" "0/0" "-1/3" "a/b" "3")
  execute_process(COMMAND "${CLI}" cloud --res 32 --quiet --brick ${bad} -o "${WORK_DIR}/bad.vdb"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(rc EQUAL 0 OR EXISTS "${WORK_DIR}/bad.vdb" OR NOT err MATCHES "^vdbnoise: error: [^\n]*\n$")
    message(FATAL_ERROR "brick merge: --brick ${bad} gave ${rc}: ${err}")
  endif()
endforeach()
execute_process(COMMAND env -u SLURM_ARRAY_TASK_ID -u SLURM_ARRAY_TASK_COUNT "${CLI}" cloud --res 32
                        --quiet --brick auto -o "${WORK_DIR}/bad.vdb"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR EXISTS "${WORK_DIR}/bad.vdb" OR NOT err MATCHES "SLURM_ARRAY_TASK")
  message(FATAL_ERROR "brick merge: --brick auto outside a job array gave ${rc}: ${err}")
endif()
# A missing part and parts of different scenes: merge refuses, no output.
execute_process(COMMAND "${CLI}" merge "${WORK_DIR}/cloud7_0.vdb" "${WORK_DIR}/cloud7_1.vdb"
                        -o "${WORK_DIR}/bad.vdb" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR EXISTS "${WORK_DIR}/bad.vdb")
  message(FATAL_ERROR "brick merge: merging 2 of 7 bricks gave ${rc}: ${err}")
endif()
execute_process(COMMAND "${CLI}" merge "${WORK_DIR}/cloud_0.vdb" "${WORK_DIR}/fbm_1.vdb"
                        -o "${WORK_DIR}/bad.vdb" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR EXISTS "${WORK_DIR}/bad.vdb")
  message(FATAL_ERROR "brick merge: merging parts of two scenes gave ${rc}: ${err}")
endif()
message(STATUS "brick merge: every merge equals its single-process run; bad input refused")
