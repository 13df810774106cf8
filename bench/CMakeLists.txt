find_package(benchmark REQUIRED)

# Worley: ns per evaluation of F1/F2/F3 per metric and density.
add_executable(vdbnoise_bench_worley BenchWorley.cc)
target_link_libraries(vdbnoise_bench_worley PRIVATE vdbnoise::vdbnoise benchmark::benchmark
                                                    vdbnoise_options)

# Run time against error (bench/BenchMain.cc lists the sections, one file each): kernel speeds,
# the CLI's breakdown, the Pareto front and the octave-bias search, sparse savings, written to
# bench/results/*.csv; plot with `/usr/bin/python3 bench/plot_pareto.py`. Run from the source
# directory:
#   build/bench/vdbnoise_bench --out bench/results
add_executable(vdbnoise_bench BenchMain.cc BenchUtil.cc BenchKernels.cc BenchCli.cc
                              BenchPareto.cc AliasError.cc BenchSparse.cc BenchCloud.cc BenchFarm.cc
                              BenchLod.cc
                              ${PROJECT_SOURCE_DIR}/cli/HeapTuning.cc)
target_include_directories(vdbnoise_bench PRIVATE ${PROJECT_SOURCE_DIR}/cli
                                                  ${PROJECT_SOURCE_DIR}/lib/src)
target_link_libraries(vdbnoise_bench PRIVATE vdbnoise::vdbnoise vdbnoise_options)
if(TARGET vdbnoise_cli)
  target_compile_definitions(vdbnoise_bench PRIVATE VDBNOISE_CLI="$<TARGET_FILE:vdbnoise_cli>")
  add_dependencies(vdbnoise_bench vdbnoise_cli)
endif()
# A tiny configuration of every section, so the benchmark cannot rot (not a timing test).
add_test(NAME Bench.Smoke
         COMMAND vdbnoise_bench --quick --out ${CMAKE_CURRENT_BINARY_DIR}/smoke-results)
set_tests_properties(Bench.Smoke PROPERTIES LABELS bench TIMEOUT 600
                     PASS_REGULAR_EXPRESSION "vdbnoise_bench: done")
