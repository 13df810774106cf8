# libFuzzer targets (VDBNOISE_FUZZ=ON, clang only): the scene parser and the CSV reader of
# `vdbnoise sample`. The library is compiled with -fsanitize=fuzzer-no-link,address,undefined by
# the top-level options; these link libFuzzer's main. .ci/sanitize.sh runs each from the seed
# corpus in corpus/<name> for a bounded time.
find_package(CLI11 REQUIRED)

add_executable(FuzzScene FuzzScene.cc)
target_link_libraries(FuzzScene PRIVATE vdbnoise::vdbnoise vdbnoise_options)
target_link_options(FuzzScene PRIVATE -fsanitize=fuzzer)

add_executable(FuzzSampleCsv FuzzSampleCsv.cc ${PROJECT_SOURCE_DIR}/cli/Csv.cc)
target_include_directories(FuzzSampleCsv PRIVATE ${PROJECT_SOURCE_DIR}/cli)
target_link_libraries(FuzzSampleCsv PRIVATE vdbnoise::vdbnoise CLI11::CLI11 vdbnoise_options)
target_link_options(FuzzSampleCsv PRIVATE -fsanitize=fuzzer)
