# A project that uses the installed vdbnoise package the way a user's project would.
cmake_minimum_required(VERSION 3.18)
project(vdbnoise_consumer LANGUAGES CXX)

find_package(vdbnoise 0.1 REQUIRED CONFIG)

add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE vdbnoise::vdbnoise)

# A consumer of the noise core alone: no OpenVDB on its link line (RunPackageTest checks it).
add_executable(consumer_core core_main.cc)
target_link_libraries(consumer_core PRIVATE vdbnoise::core)
