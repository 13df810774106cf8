find_package(CLI11 REQUIRED)

add_executable(vdbnoise_cli
  main.cc
  Progress.cc
  VolumeOptions.cc
  CloudCommand.cc
  MarbleCommand.cc
  FieldCommand.cc
  RunCommand.cc
  Csv.cc
  NoiseOptions.cc
  SampleCommand.cc
  PointsCommand.cc
  SliceCommand.cc
  InfoCommand.cc
  MergeCommand.cc
  HeapTuning.cc
)
set_target_properties(vdbnoise_cli PROPERTIES OUTPUT_NAME vdbnoise)
target_link_libraries(vdbnoise_cli PRIVATE vdbnoise::vdbnoise CLI11::CLI11 vdbnoise_options)
# The library may be shared (Debian's FindOpenVDB sets BUILD_SHARED_LIBS): find it beside bin/.
set_target_properties(vdbnoise_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS vdbnoise_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
