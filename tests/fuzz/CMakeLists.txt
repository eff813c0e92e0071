# Fuzz harnesses (docs/fuzzing.md). One source per input kind; each is built
#  - with SCANTOUR_FUZZ=ON (clang) as fuzz_<name>, a libFuzzer binary (tools/fuzz.sh runs them);
#  - otherwise, with the tests, as replay_<name> over replay_main.cpp: ctest replays the seed
#    corpus (corpus/<name>) and the saved inputs of fixed defects (regressions/<name>, when
#    there), so the ordinary and sanitizer builds check them on every run.

enable_testing()
set(SCANTOUR_FUZZ_TARGETS "")

function(scantour_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCE;LIBS;DEFINES" ${ARGN})
  set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND dirs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  if(SCANTOUR_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${ARG_SOURCE})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    set(exe replay_${name})
    add_executable(${exe} ${ARG_SOURCE} replay_main.cpp)
  endif()
  target_link_libraries(${exe} PRIVATE ${ARG_LIBS})
  target_compile_definitions(${exe} PRIVATE ${ARG_DEFINES})
  scantour_warnings(${exe})
  # Both kinds run each file once when given files or folders (libFuzzer does so for files).
  if(SCANTOUR_FUZZ)
    add_test(NAME Fuzz.corpus_${name} COMMAND ${exe} -runs=0 ${dirs})
  else()
    add_test(NAME Fuzz.corpus_${name} COMMAND ${exe} ${dirs})
  endif()
  set_tests_properties(Fuzz.corpus_${name} PROPERTIES TIMEOUT 120 ENVIRONMENT "TMPDIR=${CMAKE_CURRENT_BINARY_DIR}")
  set(SCANTOUR_FUZZ_TARGETS ${SCANTOUR_FUZZ_TARGETS} ${exe} PARENT_SCOPE)
endfunction()

set(cloud_libs scantour::scantour_cloud)
scantour_fuzz_target(pcd SOURCE fuzz_cloud.cpp LIBS ${cloud_libs} DEFINES FUZZ_EXT=".pcd")
scantour_fuzz_target(ply SOURCE fuzz_cloud.cpp LIBS ${cloud_libs} DEFINES FUZZ_EXT=".ply")
scantour_fuzz_target(las SOURCE fuzz_cloud.cpp LIBS ${cloud_libs} DEFINES FUZZ_EXT=".las")
scantour_fuzz_target(text SOURCE fuzz_cloud.cpp LIBS ${cloud_libs} DEFINES FUZZ_EXT=".xyz")
scantour_fuzz_target(kitti SOURCE fuzz_cloud.cpp LIBS ${cloud_libs} DEFINES FUZZ_EXT=".bin")
scantour_fuzz_target(bt SOURCE fuzz_bt.cpp LIBS scantour::scantour_density)
scantour_fuzz_target(scenario SOURCE fuzz_scenario.cpp LIBS scantour::scantour_io)
scantour_fuzz_target(tsplib SOURCE fuzz_instance.cpp LIBS scantour::scantour_io DEFINES FUZZ_TSPLIB)
scantour_fuzz_target(coverage SOURCE fuzz_instance.cpp LIBS scantour::scantour_io DEFINES FUZZ_COVERAGE)

# `cmake --build B --target fuzz_all` builds every harness and only the libraries they need.
add_custom_target(fuzz_all DEPENDS ${SCANTOUR_FUZZ_TARGETS})
