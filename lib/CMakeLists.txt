find_package(glm REQUIRED)
find_package(TBB REQUIRED)
# Config mode: OpenVDB's module directory below has an incompatible FindOpenEXR.cmake.
find_package(OpenEXR CONFIG REQUIRED)
find_package(PNG REQUIRED)
# Debian's OpenVDB ships a Find module, not a config package.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB
     /usr/local/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(nlohmann_json REQUIRED)
# Mesh shapes (src/vdb/Shape.cc): Debian's libassimp-dev.
find_package(assimp REQUIRED)

# Two libraries, one per dependency level (docs/ARCHITECTURE.md):
#   vdbnoise::core      noise, leaf kernels, fields: GLM and TBB only, no OpenVDB
#   vdbnoise::vdbnoise  sampler, files, slices, scenes: adds OpenVDB, OpenEXR, libpng, JSON
add_library(vdbnoise_core
  src/noise/Perlin.cc
  src/noise/Fractal.cc
  src/noise/Noise.cc
  src/noise/Worley.cc
  src/noise/Batch.cc
  src/noise/Animation.cc
  src/kernels/LeafKernels.cc
  src/kernels/WorleyLeaf.cc
  src/field/Field.cc
  src/field/FieldBase.cc
  src/field/DensityNodes.cc
  src/field/NoiseFields.cc
  src/field/WorleyFields.cc
  src/field/ShapeFields.cc
  src/field/CurlField.cc
)
add_library(vdbnoise::core ALIAS vdbnoise_core)
set_target_properties(vdbnoise_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
target_include_directories(vdbnoise_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vdbnoise_core PUBLIC glm::glm TBB::tbb
                                    PRIVATE $<BUILD_INTERFACE:vdbnoise_options>)
# Kernels compiled here and inlined into users must not be contracted into FMAs either.
target_compile_options(vdbnoise_core INTERFACE -ffp-contract=off)
target_compile_features(vdbnoise_core PUBLIC cxx_std_17)

add_library(vdbnoise
  src/vdb/ContentUuid.cc
  src/vdb/DirectFile.cc
  src/vdb/Io.cc
  src/vdb/ParallelBuffers.cc
  src/vdb/VdbFile.cc
  src/vdb/GridInfoText.cc
  src/vdb/Slice.cc
  src/vdb/Sampler.cc
  src/vdb/Shape.cc
  src/scene/Params.cc
  src/vdb/Bricks.cc
  src/vdb/Merge.cc
  src/vdb/Nano.cc
  src/vdb/Lod.cc
  src/scene/Scene.cc
  src/scene/CloudRecipe.cc
  src/scene/LevelSetDistance.cc
  src/scene/SceneJson.cc
  src/scene/Cloud.cc
  src/scene/Cloudscape.cc
  src/scene/RunScene.cc
)
add_library(vdbnoise::vdbnoise ALIAS vdbnoise)
target_include_directories(vdbnoise PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vdbnoise PUBLIC vdbnoise_core OpenVDB::openvdb
                               PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vdbnoise_options>)
set_target_properties(vdbnoise PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Leaf kernels (detail/LeafKernels.h): src/kernels/LeafKernels.inl compiled once per instruction
# set and chosen at run time, so the binary runs on any x86-64 and uses AVX-512 where it exists.
# Only IEEE arithmetic without contraction (-ffp-contract=off above), so every variant gives the
# same bits (-fno-math-errno only lets √ and floor vectorise; the kernels never read errno).
set(vdbnoise_kernel_sources src/kernels/LeafKernelsScalar.cc src/kernels/LeafKernelsSse2.cc)
set_source_files_properties(src/kernels/LeafKernelsScalar.cc PROPERTIES COMPILE_OPTIONS
  "-O3;-fno-math-errno;$<IF:$<CXX_COMPILER_ID:GNU>,-fno-tree-vectorize;-fno-tree-slp-vectorize,-fno-vectorize;-fno-slp-vectorize>")
set_source_files_properties(src/kernels/LeafKernelsSse2.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  list(APPEND vdbnoise_kernel_sources src/kernels/LeafKernelsAvx2.cc src/kernels/LeafKernelsAvx512.cc)
  set_source_files_properties(src/kernels/LeafKernelsAvx2.cc PROPERTIES COMPILE_OPTIONS
    "-O3;-fno-math-errno;-mavx2;-mpopcnt;-mbmi;-mbmi2")
  set_source_files_properties(src/kernels/LeafKernelsAvx512.cc PROPERTIES COMPILE_OPTIONS
    "-O3;-fno-math-errno;-mavx512f;-mavx512vl;-mavx512bw;-mavx512dq;-mavx2;-mpopcnt;-mbmi;-mbmi2;-mprefer-vector-width=512")
  target_compile_definitions(vdbnoise_core PRIVATE VDBNOISE_HAVE_AVX2_KERNELS=1 VDBNOISE_HAVE_AVX512_KERNELS=1)
endif()
target_sources(vdbnoise_core PRIVATE ${vdbnoise_kernel_sources})

# Slices: OpenEXR's C++ API and libpng, private (a static library still exports them as
# link-only dependencies, which the package config finds).
target_link_libraries(vdbnoise PRIVATE OpenEXR::OpenEXR PNG::PNG)
# Mesh import, private to Shape.cc; a static library exports it as a link-only dependency, which
# the package config then finds (VDBNOISE_FIND_ASSIMP).
target_link_libraries(vdbnoise PRIVATE assimp::assimp)
get_target_property(vdbnoise_library_type vdbnoise TYPE)
if(vdbnoise_library_type STREQUAL "STATIC_LIBRARY")
  set(VDBNOISE_FIND_ASSIMP ON)
else()
  set(VDBNOISE_FIND_ASSIMP OFF)
endif()

# The installed package: headers, both libraries and an exported config giving vdbnoise::core
# and vdbnoise::vdbnoise.
include(CMakePackageConfigHelpers)
set(VDBNOISE_CONFIG_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/vdbnoise)
install(TARGETS vdbnoise_core vdbnoise EXPORT vdbnoiseTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/vdbnoise DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT vdbnoiseTargets NAMESPACE vdbnoise:: DESTINATION ${VDBNOISE_CONFIG_INSTALL_DIR})
# Where Debian's FindOpenVDB.cmake was found, for the config to find OpenVDB the same way.
find_path(VDBNOISE_OPENVDB_MODULE_DIR FindOpenVDB.cmake PATHS ${CMAKE_MODULE_PATH} NO_DEFAULT_PATH)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/vdbnoiseConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/vdbnoiseConfig.cmake
                              INSTALL_DESTINATION ${VDBNOISE_CONFIG_INSTALL_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vdbnoiseConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vdbnoiseConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/vdbnoiseConfigVersion.cmake
        DESTINATION ${VDBNOISE_CONFIG_INSTALL_DIR})
