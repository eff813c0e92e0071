# Installs the build tree into a fresh prefix, then configures, builds and runs the consumer
# project against it. Called by CTest with -DBUILD_DIR, -DSOURCE_DIR, -DWORK_DIR.
file(REMOVE_RECURSE "${WORK_DIR}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
# The installed Python module (when built: -DPYTHON, -DPYTHON_DIR) finds the installed libraries.
if(PYTHON)
  execute_process(COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${WORK_DIR}/prefix/${PYTHON_DIR}"
                          "${PYTHON}" -c "import scantour; print(scantour.__file__)"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc OR NOT out MATCHES "${WORK_DIR}/prefix/")
    message(FATAL_ERROR "the installed Python module does not import: ${rc} ${out} ${err}")
  endif()
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/consumer" -B "${WORK_DIR}/build"
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                        -DEXAMPLES_DIR=${SOURCE_DIR}/docs/examples
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer against the installed package failed: ${rc}")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" --build "${WORK_DIR}/build" RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed: ${rc}")
endif()
execute_process(COMMAND "${WORK_DIR}/build/consumer" "${SOURCE_DIR}/datasets/cross-room.ply"
                        "${SOURCE_DIR}/datasets/cross-room.scenario.yaml"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "consumer: ${out}")
if(rc)
  message(FATAL_ERROR "the consumer failed: ${rc}")
endif()
execute_process(COMMAND "${WORK_DIR}/build/survey_plan" "${SOURCE_DIR}/datasets/cross-room.ply"
                        "${SOURCE_DIR}/datasets/cross-room.scenario.yaml" "${WORK_DIR}/plan"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_QUIET)
message(STATUS "survey_plan: ${out}")
if(rc OR NOT EXISTS "${WORK_DIR}/plan/plan.json" OR NOT out MATCHES "stops")
  message(FATAL_ERROR "the embedding example failed: ${rc}")
endif()
# The installed command, run from a folder outside the repository: the paper's benchmark (its
# scenes generated in memory) and a plan on a scene the package bundles.
set(bin "${WORK_DIR}/prefix/bin/scantour")
set(elsewhere "${WORK_DIR}/elsewhere")
file(MAKE_DIRECTORY "${elsewhere}")
execute_process(COMMAND "${bin}" -q bench paper -o bench --no-histogram --exhaustive-seconds 20
                WORKING_DIRECTORY "${elsewhere}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(rc OR NOT EXISTS "${elsewhere}/bench/paper_bench.json" OR NOT out MATCHES "nine-rooms")
  message(FATAL_ERROR "the installed 'scantour bench paper' failed outside the repository: ${rc}\n${out}\n${err}")
endif()
execute_process(COMMAND "${bin}" -q bench paper -o bench --no-histogram --exhaustive-seconds 20
                        --overwrite
                WORKING_DIRECTORY "${elsewhere}" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "'scantour bench paper --overwrite' failed: ${rc}\n${err}")
endif()
set(bundled "${WORK_DIR}/prefix/share/scantour/datasets")
if(NOT EXISTS "${bundled}/cross-room.ply" OR NOT EXISTS "${bundled}/nine-rooms.scenario.yaml")
  message(FATAL_ERROR "the package does not bundle the scenes in ${bundled}")
endif()
execute_process(COMMAND "${bin}" plan "${bundled}/cross-room.ply"
                        --scenario "${bundled}/cross-room.scenario.yaml" -o plan-cross-room
                WORKING_DIRECTORY "${elsewhere}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
message(STATUS "scantour plan: ${out}")
if(rc OR NOT EXISTS "${elsewhere}/plan-cross-room/plan.json"
   OR NOT EXISTS "${elsewhere}/plan-cross-room/plan.png")
  message(FATAL_ERROR "the installed 'scantour plan' failed outside the repository: ${rc}\n${err}")
endif()
# The installed tree must not carry the heavy libraries' headers into public ones.
file(GLOB_RECURSE headers "${WORK_DIR}/prefix/include/scantour/*.hpp")
foreach(h IN LISTS headers)
  file(STRINGS "${h}" bad REGEX "#include *[<\"](pcl|octomap|embree3|ompl)/")
  if(bad)
    message(FATAL_ERROR "${h} includes a heavy library: ${bad}")
  endif()
endforeach()
