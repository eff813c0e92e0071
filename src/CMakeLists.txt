# One library per layer (see docs/design.md). Shared libraries, so that the heavy
# dependencies stay PRIVATE: a consumer of scantour::scantour never needs PCL on its own link line.

function(scantour_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(${name} SHARED ${ARG_SOURCES})
  add_library(scantour::${name} ALIAS ${name})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${name} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  scantour_warnings(${name})
  install(TARGETS ${name} EXPORT scantourTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

scantour_library(scantour_core SOURCES
  core/arc_planner.cpp
  core/campaign.cpp
  core/geometry.cpp
  core/input_file.cpp
  core/parallel.cpp
  core/point_metric.cpp
  core/random.cpp
  core/duration.cpp
  core/scenario.cpp
  core/status.cpp
  core/text.cpp
  core/visibility_matrix.cpp)
target_link_libraries(scantour_core PUBLIC Eigen3::Eigen PRIVATE Threads::Threads)

scantour_library(scantour_cloud SOURCES
  cloud/binary_readers.cpp
  cloud/common.cpp
  cloud/extent.cpp
  cloud/load.cpp
  cloud/pcd_reader.cpp
  cloud/pcl_adapter.cpp
  cloud/ply_reader.cpp
  cloud/text_reader.cpp)
target_link_libraries(scantour_cloud PUBLIC scantour_core)
# PCL only for the one adapter file's sake; its headers come in as SYSTEM (no warnings).
target_include_directories(scantour_cloud SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(scantour_cloud PRIVATE pcl_common pcl_io pcl_io_ply)

scantour_library(scantour_density SOURCES
  density/navigability.cpp
  density/navigability_io.cpp
  density/navigability_sweep.cpp
  density/occupancy_map.cpp)
target_link_libraries(scantour_density PUBLIC scantour_core scantour_cloud)
target_include_directories(scantour_density SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(scantour_density PRIVATE ${OCTOMAP_LIBRARIES})

scantour_library(scantour_visibility SOURCES
  visibility/drive_observation.cpp
  visibility/embree_occlusion.cpp
  visibility/viewpoints.cpp
  visibility/sight_lines.cpp
  visibility/voxel_march.cpp visibility/sensor.cpp)
target_link_libraries(scantour_visibility PUBLIC scantour_core scantour_density PRIVATE embree Threads::Threads)

scantour_library(scantour_motion SOURCES
  motion/curves.cpp
  motion/distance_field.cpp
  motion/hybrid_astar.cpp
  motion/ompl_baseline.cpp
  motion/smoother.cpp
  motion/vehicle.cpp)
target_link_libraries(scantour_motion PUBLIC scantour_core scantour_density)
target_include_directories(scantour_motion SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(scantour_motion PRIVATE ${OMPL_LIBRARIES})

scantour_library(scantour_tour SOURCES
  tour/arc_cache.cpp
  tour/atsp.cpp
  tour/bound.cpp
  tour/coordinate_oracle.cpp
  tour/coverage_state.cpp
  tour/drive_credit.cpp
  tour/engine.cpp
  tour/engine_moves.cpp
  tour/exact.cpp
  tour/lk.cpp
  tour/local_search.cpp
  tour/lp_bound.cpp
  tour/lp_cuts.cpp
  tour/max_flow.cpp
  tour/nearest.cpp
  tour/paper.cpp
  tour/problem.cpp
  tour/refine.cpp
  tour/search.cpp
  tour/split.cpp
  tour/sparse_bound.cpp
  tour/sparse_cost.cpp
  tour/tsp_bound.cpp
  tour/tsp_search.cpp)
target_link_libraries(scantour_tour PUBLIC scantour_core PRIVATE Threads::Threads PkgConfig::CLP)

scantour_library(scantour_revisit SOURCES
  revisit/ekf_slam.cpp
  revisit/ordering.cpp
  revisit/plan.cpp
  revisit/slam_consistency.cpp
  revisit/slam_world.cpp
  revisit/study.cpp
  revisit/vlu.cpp)
target_link_libraries(scantour_revisit PUBLIC scantour_core scantour_tour Eigen3::Eigen)

scantour_library(scantour_synthetic SOURCES
  synthetic/city.cpp
  synthetic/district.cpp
  synthetic/scenes.cpp)
target_link_libraries(scantour_synthetic PUBLIC scantour_core)

scantour_library(scantour_io SOURCES
  io/campaign_io.cpp
  io/drawing_file.cpp
  io/files.cpp
  io/georef.cpp
  io/gpkg_writer.cpp
  io/instance_io.cpp
  io/las.cpp
  io/las_crs.cpp
  io/map_io.cpp
  io/map_overlays.cpp
  io/map_sheets.cpp
  io/plots.cpp
  io/poi_csv.cpp
  io/poi_layer.cpp
  io/poi_layer_ogr.cpp
  io/render.cpp
  io/scenario_io.cpp)
target_link_libraries(scantour_io PUBLIC scantour_core
                      PRIVATE yaml-cpp nlohmann_json::nlohmann_json PkgConfig::CAIRO PkgConfig::PROJ GDAL::GDAL)

scantour_library(scantour_planner SOURCES
  planner/artefacts.cpp
  planner/map_job.cpp
  planner/start_pose.cpp
  planner/options.cpp
  planner/plan.cpp
  planner/plan_run.cpp
  planner/poi_merge.cpp
  planner/shifts.cpp
  planner/scenario_inputs.cpp
  planner/shut_in.cpp
  planner/planner.cpp
  planner/stage_drive.cpp
  planner/stage_keys.cpp
  planner/stage_tour.cpp
  planner/tile.cpp)
target_link_libraries(scantour_planner PUBLIC scantour_core scantour_cloud scantour_density scantour_visibility scantour_motion scantour_tour scantour_synthetic scantour_io
                      PRIVATE nlohmann_json::nlohmann_json)

# The files that show a map job and a plan: io/ in namespace, above planner/ in the layers
# (it reads planner::Plan and planner::MapJob), so that planner.hpp carries no io types.
scantour_library(scantour_plan_files SOURCES
  io/map_files.cpp
  io/plan_files.cpp
  io/plan_layers.cpp)
target_link_libraries(scantour_plan_files PUBLIC scantour_planner scantour_io
                      PRIVATE nlohmann_json::nlohmann_json)

# The studies: the paper bench and the revisit study's files, on top of the planner, the plan's
# files and revisit/.
scantour_library(scantour_studies SOURCES
  studies/paper_bench.cpp
  studies/revisit_study.cpp)
target_link_libraries(scantour_studies PUBLIC scantour_core scantour_cloud scantour_tour scantour_revisit scantour_synthetic scantour_io scantour_planner scantour_plan_files
                      PRIVATE nlohmann_json::nlohmann_json)

# The campaign: tiles of many scans as tasks on one process or Open MPI ranks, and their
# stitch (MPI only in campaign/mpi_engine.cpp, when CMake finds it).
scantour_library(scantour_campaign SOURCES
  campaign/engine.cpp
  campaign/layout.cpp
  campaign/run.cpp
  campaign/stitch.cpp)
target_link_libraries(scantour_campaign PUBLIC scantour_planner scantour_plan_files
                      PRIVATE nlohmann_json::nlohmann_json)
if(MPI_CXX_FOUND)
  target_sources(scantour_campaign PRIVATE campaign/mpi_engine.cpp)
  target_compile_definitions(scantour_campaign PRIVATE SCANTOUR_WITH_MPI)
  target_link_libraries(scantour_campaign PRIVATE MPI::MPI_CXX)
endif()

# The umbrella target a user links: find_package(scantour) gives scantour::scantour.
add_library(scantour INTERFACE)
add_library(scantour::scantour ALIAS scantour)
target_link_libraries(scantour INTERFACE scantour_core scantour_cloud scantour_density scantour_visibility scantour_motion scantour_tour scantour_revisit scantour_synthetic scantour_io scantour_planner scantour_plan_files scantour_studies scantour_campaign)
install(TARGETS scantour EXPORT scantourTargets)
