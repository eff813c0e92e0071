# A tiny project that uses an installed scantour the way a user's project would.
cmake_minimum_required(VERSION 3.25)
project(scantour_consumer LANGUAGES CXX)
find_package(scantour 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE scantour::scantour)
target_compile_features(consumer PRIVATE cxx_std_20)

# The embedding example of docs/examples (docs/embedding.md), built the same way.
if(EXAMPLES_DIR)
  add_executable(survey_plan ${EXAMPLES_DIR}/survey_plan.cpp)
  target_link_libraries(survey_plan PRIVATE scantour::scantour)
  target_compile_features(survey_plan PRIVATE cxx_std_20)
endif()
