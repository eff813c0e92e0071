find_package(GTest REQUIRED)
include(GoogleTest)

# Where the tests find data: the repo's datasets/ and, when it is there, ../shared beside the
# repo (real scans; tests that need them skip with a message when it is absent).
set(SCANTOUR_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared folder with real scans")

function(scantour_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SCANTOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCANTOUR_SHARED_DIR="${SCANTOUR_SHARED_DIR}"
    SCANTOUR_CLI="$<TARGET_FILE:scantour_cli>")
  scantour_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

scantour_test(test_core SOURCES unit/test_core.cpp LIBS scantour::scantour_core)
scantour_test(test_cloud SOURCES unit/test_cloud.cpp LIBS scantour::scantour_cloud scantour::scantour_io)
scantour_test(test_scenario SOURCES unit/test_scenario.cpp LIBS scantour::scantour_io)
scantour_test(test_synthetic SOURCES unit/test_synthetic.cpp
              LIBS scantour::scantour_synthetic scantour::scantour_cloud scantour::scantour_io)
scantour_test(test_real_data SOURCES unit/test_real_data.cpp LIBS scantour::scantour_cloud)
scantour_test(test_cli SOURCES unit/test_cli.cpp ../tools/scantour/progress.cpp LIBS scantour::scantour_core nlohmann_json::nlohmann_json)
add_dependencies(test_cli scantour_cli)
scantour_test(test_golden SOURCES unit/test_golden.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_golden scantour_cli)
scantour_test(test_translation SOURCES unit/test_translation.cpp
              LIBS scantour::scantour nlohmann_json::nlohmann_json)
scantour_test(test_budget SOURCES unit/test_budget.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
add_dependencies(test_budget scantour_cli)
scantour_test(test_output SOURCES unit/test_output.cpp LIBS scantour::scantour_io)
add_dependencies(test_output scantour_cli)

add_subdirectory(malformed)

# The installed package, used from a separate project (find_package(scantour)).
# With the Python module built, it also imports the installed module (its RPATH).
set(_consumer_python "")
if(SCANTOUR_PYTHON)
  set(_consumer_python -DPYTHON=${Python3_EXECUTABLE} -DPYTHON_DIR=${SCANTOUR_PYTHON_INSTALL_DIR})
endif()
add_test(NAME consumer_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer-test ${_consumer_python}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer_package PROPERTIES TIMEOUT 600)
scantour_test(test_visibility SOURCES unit/test_visibility.cpp LIBS scantour::scantour)
scantour_test(test_density SOURCES unit/test_density.cpp LIBS scantour::scantour)
scantour_test(test_unobservable SOURCES unit/test_unobservable.cpp LIBS scantour::scantour)
scantour_test(test_reachability SOURCES unit/test_reachability.cpp LIBS scantour::scantour)
scantour_test(test_motion SOURCES unit/test_motion.cpp LIBS scantour::scantour)
scantour_test(test_drive SOURCES unit/test_drive.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
scantour_test(test_reverse SOURCES unit/test_reverse.cpp LIBS scantour::scantour)
scantour_test(test_tour SOURCES unit/test_tour.cpp LIBS scantour::scantour_tour)
scantour_test(test_atsp SOURCES unit/test_atsp.cpp LIBS scantour::scantour_tour)
scantour_test(test_split SOURCES unit/test_split.cpp LIBS scantour::scantour_tour)
scantour_test(test_shifts SOURCES unit/test_shifts.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
scantour_test(test_lp_bound SOURCES unit/test_lp_bound.cpp LIBS scantour::scantour_tour)
scantour_test(test_tour_state SOURCES unit/test_tour_state.cpp
              LIBS scantour::scantour_tour scantour::scantour_motion)
scantour_test(test_search SOURCES unit/test_search.cpp LIBS scantour::scantour)
scantour_test(test_sparse SOURCES unit/test_sparse.cpp LIBS scantour::scantour)
scantour_test(test_lk SOURCES unit/test_lk.cpp LIBS scantour::scantour_tour scantour::scantour_io)
scantour_test(test_instances SOURCES unit/test_instances.cpp LIBS scantour::scantour_tour scantour::scantour_io)
scantour_test(test_plan SOURCES unit/test_plan.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
scantour_test(test_stages SOURCES unit/test_stages.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
scantour_test(test_tiles SOURCES unit/test_tiles.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
scantour_test(test_campaign SOURCES unit/test_campaign.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
add_dependencies(test_plan scantour_cli)
scantour_test(test_duration SOURCES unit/test_duration.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
add_dependencies(test_duration scantour_cli)
scantour_test(test_poi_layer SOURCES unit/test_poi_layer.cpp
              LIBS scantour::scantour GDAL::GDAL nlohmann_json::nlohmann_json)
add_dependencies(test_poi_layer scantour_cli)
scantour_test(test_gpkg SOURCES unit/test_gpkg.cpp
              LIBS scantour::scantour GDAL::GDAL nlohmann_json::nlohmann_json)
scantour_test(test_revisit SOURCES unit/test_revisit.cpp LIBS scantour::scantour_revisit scantour::scantour_tour)
scantour_test(test_render SOURCES unit/test_render.cpp LIBS scantour::scantour PkgConfig::CAIRO)
scantour_test(test_docs_pictures SOURCES unit/test_docs_pictures.cpp LIBS scantour::scantour PkgConfig::CAIRO)
scantour_test(test_surface SOURCES unit/test_surface.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
add_dependencies(test_surface scantour_cli)
scantour_test(test_district SOURCES unit/test_district.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
scantour_test(test_arc_bounds SOURCES unit/test_arc_bounds.cpp LIBS scantour::scantour)
scantour_test(test_poi_merge SOURCES unit/test_poi_merge.cpp LIBS scantour::scantour nlohmann_json::nlohmann_json)
add_dependencies(test_district scantour_cli)
scantour_test(test_city SOURCES unit/test_city.cpp
              LIBS scantour::scantour yaml-cpp nlohmann_json::nlohmann_json)
add_dependencies(test_city scantour_cli)
scantour_test(test_ground SOURCES unit/test_ground.cpp LIBS scantour::scantour scantour::scantour_synthetic)

# The size check (issue 23): no function in src/ over 200 lines, no file over 700
# (tests/style/code_size.hpp says how they are counted).
add_library(scantour_code_size STATIC style/code_size.cpp)
scantour_warnings(scantour_code_size)
add_executable(check_code_size style/check_code_size.cpp)
target_link_libraries(check_code_size PRIVATE scantour_code_size)
scantour_warnings(check_code_size)
scantour_test(test_code_size SOURCES style/test_code_size.cpp LIBS scantour_code_size)
add_test(NAME CodeSize.Src COMMAND check_code_size ${PROJECT_SOURCE_DIR}/src 200 700)

# The campaign under Open MPI (when scantour was built with it): -np 2 against -np 1, the same
# bytes. Open MPI refuses to run as root without the two variables (CI runs as root in a
# container, where vader's single-copy mechanism must be off).
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_test(NAME Campaign.MpiTwoRanksWriteTheBytesOfOne
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/campaign/mpi_campaign.sh $<TARGET_FILE:scantour_cli>
                   ${MPIEXEC_EXECUTABLE})
  set_tests_properties(Campaign.MpiTwoRanksWriteTheBytesOfOne PROPERTIES TIMEOUT 180
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
endif()
