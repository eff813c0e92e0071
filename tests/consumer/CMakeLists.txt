# A tiny project that uses an installed scantour the way a user's project would.
cmake_minimum_required(VERSION 3.25)
project(scantour_consumer LANGUAGES CXX)
find_package(scantour 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE scantour::scantour)
target_compile_features(consumer PRIVATE cxx_std_20)
