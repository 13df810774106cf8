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

add_library(vdbnoise
  src/Perlin.cc
  src/Fractal.cc
  src/Noise.cc
  src/Io.cc
  src/VdbFile.cc
  src/Slice.cc
  src/Field.cc
  src/CurlField.cc
  src/Sampler.cc
  src/Scene.cc
  src/Worley.cc
  src/Batch.cc
  src/LeafKernels.cc
  src/WorleyLeaf.cc
)
add_library(vdbnoise::vdbnoise ALIAS vdbnoise)
target_include_directories(vdbnoise PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vdbnoise PUBLIC glm::glm OpenVDB::openvdb TBB::tbb
                               PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:vdbnoise_options>)
# Kernels compiled here and inlined into users must not be contracted into FMAs either.
target_compile_options(vdbnoise INTERFACE -ffp-contract=off)
target_compile_features(vdbnoise PUBLIC cxx_std_17)
set_target_properties(vdbnoise PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Leaf kernels (detail/LeafKernels.h): src/LeafKernels.inl compiled once per instruction set and
# chosen at run time, so the binary runs on any x86-64 and uses AVX-512 where it exists. Only IEEE
# arithmetic without contraction (-ffp-contract=off above), so every variant gives the same bits
# (-fno-math-errno only lets √ and floor vectorise; the kernels never read errno).
set(vdbnoise_kernel_sources src/LeafKernelsScalar.cc src/LeafKernelsSse2.cc)
set_source_files_properties(src/LeafKernelsScalar.cc PROPERTIES COMPILE_OPTIONS
  "-O3;-fno-math-errno;$<IF:$<CXX_COMPILER_ID:GNU>,-fno-tree-vectorize;-fno-tree-slp-vectorize,-fno-vectorize;-fno-slp-vectorize>")
set_source_files_properties(src/LeafKernelsSse2.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  list(APPEND vdbnoise_kernel_sources src/LeafKernelsAvx2.cc src/LeafKernelsAvx512.cc)
  set_source_files_properties(src/LeafKernelsAvx2.cc PROPERTIES COMPILE_OPTIONS
    "-O3;-fno-math-errno;-mavx2;-mpopcnt;-mbmi;-mbmi2")
  set_source_files_properties(src/LeafKernelsAvx512.cc PROPERTIES COMPILE_OPTIONS
    "-O3;-fno-math-errno;-mavx512f;-mavx512vl;-mavx512bw;-mavx512dq;-mavx2;-mpopcnt;-mbmi;-mbmi2;-mprefer-vector-width=512")
  target_compile_definitions(vdbnoise PRIVATE VDBNOISE_HAVE_AVX2_KERNELS=1 VDBNOISE_HAVE_AVX512_KERNELS=1)
endif()
target_sources(vdbnoise PRIVATE ${vdbnoise_kernel_sources})

# Slices: OpenEXR's C++ API and libpng, private (a static library still exports them as
# link-only dependencies, which the package config finds).
target_link_libraries(vdbnoise PRIVATE OpenEXR::OpenEXR PNG::PNG)

# The installed package: headers, the library and an exported config giving vdbnoise::vdbnoise.
include(CMakePackageConfigHelpers)
set(VDBNOISE_CONFIG_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/vdbnoise)
install(TARGETS vdbnoise EXPORT vdbnoiseTargets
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
