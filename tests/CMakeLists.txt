find_package(GTest REQUIRED)
include(GoogleTest)

# Reference data (pbrt's outputs, copied in so the repository stands alone) and the CLI binary
# reach the tests through compile definitions.
set(VDBNOISE_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# vdbnoise_add_test(NAME SOURCES... [LIBS ...] [LABELS ...]): one gtest executable, its tests
# registered with ctest one by one.
function(vdbnoise_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE vdbnoise::vdbnoise GTest::gtest GTest::gtest_main
                                        vdbnoise_options ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    VDBNOISE_TEST_DATA_DIR="${VDBNOISE_TEST_DATA_DIR}"
    $<$<TARGET_EXISTS:vdbnoise_cli>:VDBNOISE_CLI="$<TARGET_FILE:vdbnoise_cli>">)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(TARGET vdbnoise_cli)
    add_dependencies(${name} vdbnoise_cli)
  endif()
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  # The labels are set by a script run after the discovered tests are added: a list of labels
  # passed through gtest_discover_tests' PROPERTIES would arrive split, keeping only the first.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_LIST ${name}_TESTS)
  set(labels_script "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  file(WRITE "${labels_script}"
       "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${labels}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_script}")
  foreach(label ${labels})
    set_property(GLOBAL APPEND PROPERTY VDBNOISE_TEST_TARGETS_${label} ${name})
  endforeach()
endfunction()

# Writes targets-<label>.txt into the build's tests/ directory: the test programs of each label,
# for scripts that build only some of them (.ci/sanitize.sh). Runs once this file is done.
function(vdbnoise_write_test_targets)
  foreach(label unit cli badinput stress)
    get_property(targets GLOBAL PROPERTY VDBNOISE_TEST_TARGETS_${label})
    string(REPLACE ";" "\n" lines "${targets}")
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/targets-${label}.txt" "${lines}\n")
  endforeach()
endfunction()
cmake_language(DEFER CALL vdbnoise_write_test_targets)

vdbnoise_add_test(TestPerlin SOURCES TestPerlin.cc)
vdbnoise_add_test(TestFractal SOURCES TestFractal.cc)
vdbnoise_add_test(TestOctaveWeighting SOURCES TestOctaveWeighting.cc)
target_include_directories(TestOctaveWeighting PRIVATE ${PROJECT_SOURCE_DIR}/bench)  # Spectral.h
vdbnoise_add_test(TestTextures SOURCES TestTextures.cc)
# One translation unit per public header, each including only that header.
file(GLOB_RECURSE VDBNOISE_PUBLIC_HEADERS RELATIVE "${PROJECT_SOURCE_DIR}/lib/include"
     "${PROJECT_SOURCE_DIR}/lib/include/vdbnoise/*.h")
list(FILTER VDBNOISE_PUBLIC_HEADERS EXCLUDE REGEX "/detail/")
set(header_units)
foreach(header ${VDBNOISE_PUBLIC_HEADERS})
  string(MAKE_C_IDENTIFIER "${header}" id)
  set(unit "${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cc")
  file(WRITE "${unit}.in" "#include \"${header}\"\n")
  configure_file("${unit}.in" "${unit}" COPYONLY)
  list(APPEND header_units "${unit}")
endforeach()
vdbnoise_add_test(TestHeaders SOURCES TestHeaders.cc ${header_units})
# The @code examples of the public headers, run as written (docs/ARCHITECTURE.md, Tests).
vdbnoise_add_test(TestDocExamples SOURCES TestDocExamples.cc)
if(TARGET vdbnoise_cli)
  vdbnoise_add_test(TestCliSample SOURCES TestCliSample.cc LABELS cli)
endif()
vdbnoise_add_test(TestWorley SOURCES TestWorley.cc)
vdbnoise_add_test(TestNoiseField SOURCES TestNoiseField.cc)
if(TARGET vdbnoise_cli)
  vdbnoise_add_test(TestCliWorley SOURCES TestCliWorley.cc LABELS cli)
endif()
vdbnoise_add_test(TestGradient SOURCES TestGradient.cc)
vdbnoise_add_test(TestSampler SOURCES TestSampler.cc)
vdbnoise_add_test(TestCloudNodes SOURCES TestCloudNodes.cc)
# Cloudscapes (issue 15): writes coverage maps with libpng and OpenEXR.
find_package(PNG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
vdbnoise_add_test(TestCloudscape SOURCES TestCloudscape.cc LIBS PNG::PNG OpenEXR::OpenEXR)
find_package(nlohmann_json CONFIG REQUIRED)
vdbnoise_add_test(TestScene SOURCES TestScene.cc LIBS nlohmann_json::nlohmann_json)
# .vdb writing: the parallel leaf buffers (lib/src/vdb/ParallelBuffers.h) against OpenVDB's writer.
vdbnoise_add_test(TestWriteVdb SOURCES TestWriteVdb.cc)
target_include_directories(TestWriteVdb PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
# Direct writes and the content UUID's pieces (lib/src/vdb/DirectFile.h, ContentUuid.h).
vdbnoise_add_test(TestDirectFile SOURCES TestDirectFile.cc)
target_include_directories(TestDirectFile PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
# Bricks and merge (issue 15); the Slurm cluster test is in slurm/.
vdbnoise_add_test(TestBricks SOURCES TestBricks.cc)
# NanoVDB output; runs Debian's nanovdb_validate and nanovdb_convert (libnanovdb-tools).
vdbnoise_add_test(TestNano SOURCES TestNano.cc LABELS nanovdb)
# LOD pyramids; runs OpenVDB's vdb_lod (libopenvdb-tools) for the accuracy comparison.
vdbnoise_add_test(TestLod SOURCES TestLod.cc LABELS lod)
# The band-limited truth of the alias error: bench/Spectral.h, as the bench measures it.
target_include_directories(TestLod PRIVATE ${PROJECT_SOURCE_DIR}/bench)
vdbnoise_add_test(TestLeafKernels SOURCES TestLeafKernels.cc)
vdbnoise_add_test(TestMaskedLeaves SOURCES TestMaskedLeaves.cc)
# Per-voxel bands carried down a field (Field::evaluateLeafWithin).
vdbnoise_add_test(TestFieldBands SOURCES TestFieldBands.cc)
# Shapes from mesh and .vdb files, and the time-evolving noise (issue 12).
vdbnoise_add_test(TestShape SOURCES TestShape.cc)
vdbnoise_add_test(TestAnimation SOURCES TestAnimation.cc)
if(TARGET vdbnoise_cli)
  vdbnoise_add_test(TestCliVolume SOURCES TestCliVolume.cc LABELS cli)
  # --lod and .nvdb outputs; runs nanovdb_validate and nanovdb_convert (libnanovdb-tools).
  find_package(nlohmann_json CONFIG REQUIRED)
  vdbnoise_add_test(TestCliLod SOURCES TestCliLod.cc LIBS nlohmann_json::nlohmann_json LABELS cli nanovdb)
  vdbnoise_add_test(TestCliCloudShape SOURCES TestCliCloudShape.cc LABELS cli)
  target_include_directories(TestCliCloudShape PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
endif()
# Reliability: the CLI on bad input (one ctest per case), numerical stress, determinism and load.
if(TARGET vdbnoise_cli)
  vdbnoise_add_test(TestCliBadInput SOURCES TestCliBadInput.cc LABELS cli badinput)
  vdbnoise_add_test(TestStress SOURCES TestStress.cc LABELS stress)
endif()
# Slices, info and safe reading (issue 5); the library and CLI through one test program.
if(TARGET vdbnoise_cli)
  find_package(OpenEXR CONFIG REQUIRED)
  find_package(PNG REQUIRED)
  find_package(nlohmann_json CONFIG REQUIRED)
  vdbnoise_add_test(TestSlice SOURCES TestSlice.cc
                    LIBS OpenEXR::OpenEXR PNG::PNG nlohmann_json::nlohmann_json LABELS cli)
  # The installed package: cmake --install into a scratch prefix, then build and run a consumer.
  add_test(NAME PackageConsumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package-test
                   -DBUILD_TYPE=$<IF:$<CONFIG:>,Release,$<CONFIG>>
                   "-DREQUIRED_FILES=$<TARGET_FILE:vdbnoise>;$<TARGET_FILE:vdbnoise_cli>"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/RunPackageTest.cmake)
  set_tests_properties(PackageConsumer PROPERTIES LABELS package TIMEOUT 900)
endif()

# Blender (Debian's 3.4) imports the default cloud and the marble block and renders them with
# Cycles. CI installs it (scripts/setup.sh --with-blender); without it this test fails rather
# than skipping silently.
if(TARGET vdbnoise_cli)
  find_program(BLENDER_EXECUTABLE blender)
  set(blender_dir "${CMAKE_CURRENT_BINARY_DIR}/blender")
  if(BLENDER_EXECUTABLE)
    add_test(NAME Blender.WriteVolumes
             COMMAND sh -c "mkdir -p '${blender_dir}' && '$<TARGET_FILE:vdbnoise_cli>' cloud --quiet -o '${blender_dir}/cloud.vdb' && '$<TARGET_FILE:vdbnoise_cli>' marble --quiet -o '${blender_dir}/marble.vdb'")
    set_tests_properties(Blender.WriteVolumes PROPERTIES FIXTURES_SETUP blender_volumes LABELS blender)
    foreach(volume cloud marble)
      set(require density)
      if(volume STREQUAL marble)
        set(require density color)
      endif()
      add_test(NAME Blender.Render.${volume}
               COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
                       -P "${CMAKE_CURRENT_SOURCE_DIR}/blender/render_check.py" --
                       "${blender_dir}/${volume}.vdb" "${blender_dir}/${volume}.png"
                       --require ${require} --res 64 --samples 8)
      set_tests_properties(Blender.Render.${volume} PROPERTIES
        FIXTURES_REQUIRED blender_volumes LABELS blender TIMEOUT 600
        PASS_REGULAR_EXPRESSION "render_check: OK"
        FAIL_REGULAR_EXPRESSION "render_check: FAIL;Traceback")
    endforeach()
  else()
    add_test(NAME Blender.NotInstalled
             COMMAND sh -c "echo 'blender not found: run scripts/setup.sh --with-blender' >&2; exit 1")
  endif()
endif()

# As an artist first sees them (tests/blender/render_default.py): a file imported with Blender's
# defaults (no material, density 1), lit by a sun and rendered by Cycles, its alpha checked.
# blender_default_render(NAME FIXTURE IN.vdb OUT.png ARGS...) adds the test Blender.NAME.
function(blender_default_render name fixture input output)
  add_test(NAME Blender.${name}
           COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/blender/render_default.py" --
                   "${input}" "${output}" ${ARGN})
  set_tests_properties(Blender.${name} PROPERTIES
    FIXTURES_REQUIRED ${fixture} LABELS blender TIMEOUT 600
    PASS_REGULAR_EXPRESSION "render_default: OK"
    FAIL_REGULAR_EXPRESSION "render_default: FAIL;Traceback")
endfunction()
if(TARGET vdbnoise_cli AND BLENDER_EXECUTABLE)
  add_test(NAME Blender.WriteDefaults
           COMMAND sh -c "mkdir -p '${blender_dir}' && '$<TARGET_FILE:vdbnoise_cli>' cloud --quiet -o '${blender_dir}/default_cloud.vdb' && '$<TARGET_FILE:vdbnoise_cli>' marble --quiet -o '${blender_dir}/default_marble.vdb' && '$<TARGET_FILE:vdbnoise_cli>' cloudscape --quiet -o '${blender_dir}/default_cloudscape.vdb'")
  set_tests_properties(Blender.WriteDefaults PROPERTIES FIXTURES_SETUP blender_defaults LABELS blender)
  # The default cloud, marble block and cloudscape: an opaque core (alpha >= 0.9 over at least
  # half of the silhouette) with translucent edges (the cloudscape's clouds are a few pixels wide
  # at 96, so 240).
  set(render_res_cloud 96)
  set(render_res_marble 96)
  set(render_res_cloudscape 240)
  foreach(volume cloud marble cloudscape)
    blender_default_render(Default.${volume} blender_defaults
                           "${blender_dir}/default_${volume}.vdb" "${blender_dir}/default_${volume}.png"
                           --res ${render_res_${volume}} --samples 8 --min-opaque 0.5 --max-opaque 0.985)
  endforeach()
  # A cloud from a torus mesh the test writes (docs/torus_obj.py, 40 m across at (0, 0, 10)),
  # seen from above: the ring is opaque, its hole clear.
  add_test(NAME Blender.WriteTorus
           COMMAND sh -c "mkdir -p '${blender_dir}' && /usr/bin/python3 '${PROJECT_SOURCE_DIR}/docs/torus_obj.py' '${blender_dir}/torus.obj' && '$<TARGET_FILE:vdbnoise_cli>' cloud --shape '${blender_dir}/torus.obj' --res 96 --billow 0.1 --quiet -o '${blender_dir}/torus_cloud.vdb'")
  set_tests_properties(Blender.WriteTorus PROPERTIES FIXTURES_SETUP blender_torus LABELS blender)
  blender_default_render(Shape.torus blender_torus "${blender_dir}/torus_cloud.vdb"
                         "${blender_dir}/torus_cloud.png"
                         --res 96 --samples 8 --view top --min-opaque 0.5 --clear-centre)
  # A 4-frame animation (`--frames 1:4 -o cloud_####.vdb`) loads in Blender as one sequence.
  add_test(NAME Blender.WriteSequence
           COMMAND sh -c "mkdir -p '${blender_dir}/sequence' && '$<TARGET_FILE:vdbnoise_cli>' cloud --quiet --res 48 --frames 1:4 -o '${blender_dir}/sequence/cloud_####.vdb'")
  set_tests_properties(Blender.WriteSequence PROPERTIES FIXTURES_SETUP blender_sequence LABELS blender)
  blender_default_render(Sequence.cloud blender_sequence "${blender_dir}/sequence/cloud_0001.vdb"
                         "${blender_dir}/sequence.png" --res 48 --samples 4 --sequence 4)
endif()

# Curl noise through the sampler and `field --noise curl` (issue 5).
vdbnoise_add_test(TestCurlField SOURCES TestCurlField.cc LABELS unit cli)
# Blender loads the curl file's `velocity` grid (the name it looks for) and renders its density.
if(TARGET vdbnoise_cli AND BLENDER_EXECUTABLE)
  add_test(NAME Blender.WriteCurl
           COMMAND sh -c "mkdir -p '${blender_dir}' && '$<TARGET_FILE:vdbnoise_cli>' field --noise curl --res 48 --quiet -o '${blender_dir}/curl.vdb'")
  set_tests_properties(Blender.WriteCurl PROPERTIES FIXTURES_SETUP blender_curl LABELS blender)
  add_test(NAME Blender.Render.curl
           COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/blender/render_check.py" --
                   "${blender_dir}/curl.vdb" "${blender_dir}/curl.png"
                   --require density velocity --res 64 --samples 8)
  set_tests_properties(Blender.Render.curl PROPERTIES
    FIXTURES_REQUIRED blender_curl LABELS blender TIMEOUT 600
    PASS_REGULAR_EXPRESSION "render_check: OK"
    FAIL_REGULAR_EXPRESSION "render_check: FAIL;Traceback")
endif()

# Grid identity: the CLI's grids keep the topology and bits recorded before the layered refactor
# (tests/data/grid_identity_digests.txt; issue 11 changes structure, not results).
add_executable(vdb_digest tools/vdb_digest.cc)
# Links OpenVDB through the library target (OpenVDB is found in lib/); uses no vdbnoise code.
target_link_libraries(vdb_digest PRIVATE vdbnoise::vdbnoise vdbnoise_options)
if(TARGET vdbnoise_cli)
  add_test(NAME GridIdentity
           COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:vdbnoise_cli> -DDIGEST=$<TARGET_FILE:vdb_digest>
                   -DCASES=${VDBNOISE_TEST_DATA_DIR}/grid_identity_cases.txt
                   -DDIGESTS=${VDBNOISE_TEST_DATA_DIR}/grid_identity_digests.txt
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/grid-identity
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/GridIdentity.cmake)
  set_tests_properties(GridIdentity PROPERTIES LABELS cli TIMEOUT 600)
endif()

# Bricks through the CLI: `--brick K/N` parts merged by `vdbnoise merge` equal one process.
if(TARGET vdbnoise_cli)
  add_test(NAME CliBrickMerge
           COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:vdbnoise_cli> -DDIGEST=$<TARGET_FILE:vdb_digest>
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/brick-merge
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/BrickMerge.cmake)
  set_tests_properties(CliBrickMerge PROPERTIES LABELS cli TIMEOUT 900)
endif()

# A one-node Slurm cluster (issue 15): run_slurm_test.sh starts munged, slurmctld and slurmd as
# root, runs an 8-task job array of `vdbnoise cloudscape ... --brick auto`, merges the bricks and
# compares them with one process (cloudscape_final.sh); skipped (exit 77) where Slurm cannot
# start. Labelled slurm.
if(TARGET vdbnoise_cli)
  set(slurm_scape --res 320 --extent 3000,2000,400 --seed 5)
  string(REPLACE ";" " " slurm_scape_args "${slurm_scape}")
  add_test(NAME Slurm.BrickArray
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/run_slurm_test.sh --tasks 8 --timeout 240
                   "$<TARGET_FILE:vdbnoise_cli> cloudscape ${slurm_scape_args} --quiet --brick auto -o {dir}/part_$SLURM_ARRAY_TASK_ID.vdb"
                   "sh ${CMAKE_CURRENT_SOURCE_DIR}/slurm/cloudscape_final.sh $<TARGET_FILE:vdbnoise_cli> $<TARGET_FILE:vdb_digest> {dir} {n} ${slurm_scape_args}")
  set_tests_properties(Slurm.BrickArray PROPERTIES LABELS slurm TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
