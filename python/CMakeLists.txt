# The Python module `scantour` (pybind11, docs/python.md): built into build/python/, so that
# PYTHONPATH=build/python python3 -c "import scantour" works from the build tree.
pybind11_add_module(scantour_python MODULE NO_EXTRAS module.cpp convert.cpp)
set_target_properties(scantour_python PROPERTIES
  OUTPUT_NAME scantour
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
  # Installed under lib/python3.X/dist-packages, beside the prefix's lib/ (or lib/<arch>/).
  INSTALL_RPATH "$ORIGIN/../../../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(scantour_python PRIVATE scantour::scantour_planner scantour::scantour_plan_files
                                              scantour::scantour_io)
scantour_warnings(scantour_python)
install(TARGETS scantour_python LIBRARY DESTINATION ${SCANTOUR_PYTHON_INSTALL_DIR})

if(SCANTOUR_BUILD_TESTS)
  # tests/python/test_scantour.py (unittest), one CTest per test class. They compare the
  # module's plans of the nine rooms with the command's, which the fixture writes once.
  set(_cli_plan ${CMAKE_BINARY_DIR}/python-test/cli-plan)
  add_test(NAME Python.CliPlansNineRooms
           COMMAND scantour_cli --quiet plan ${PROJECT_SOURCE_DIR}/datasets/nine-rooms.ply
                   --scenario ${PROJECT_SOURCE_DIR}/datasets/nine-rooms.scenario.yaml
                   -o ${_cli_plan} --overwrite)
  set_tests_properties(Python.CliPlansNineRooms PROPERTIES FIXTURES_SETUP scantour_cli_plan)
  set(_py_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
              "SCANTOUR_CLI=$<TARGET_FILE:scantour_cli>"
              "SCANTOUR_CLI_PLAN=${_cli_plan}"
              "SCANTOUR_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
              "SCANTOUR_TEST_TMP=${CMAKE_BINARY_DIR}/python-test")
  foreach(_case PlansNineRoomsFromNumpyLikeTheCli RefusesBadInput QgisProcessingExample)
    add_test(NAME Python.${_case}
             COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/test_scantour.py
                     ${_case})
    set_tests_properties(Python.${_case} PROPERTIES ENVIRONMENT "${_py_env}" TIMEOUT 120
                                                    FIXTURES_REQUIRED scantour_cli_plan)
  endforeach()
endif()
