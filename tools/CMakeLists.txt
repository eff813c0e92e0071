add_executable(scantour_cli
  scantour/main.cpp
  scantour/cli.cpp
  scantour/cmd_bench.cpp
  scantour/cmd_campaign.cpp
  scantour/cmd_dataset.cpp
  scantour/cmd_dataset_city.cpp
  scantour/cmd_info.cpp
  scantour/cmd_map.cpp
  scantour/cmd_path.cpp
  scantour/cmd_plan.cpp
  scantour/cmd_revisit.cpp
  scantour/cmd_solve.cpp
  scantour/cmd_tile.cpp
  scantour/progress.cpp)
set_target_properties(scantour_cli PROPERTIES OUTPUT_NAME scantour)
target_include_directories(scantour_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/scantour)
target_link_libraries(scantour_cli PRIVATE scantour::scantour CLI11::CLI11 nlohmann_json::nlohmann_json)
scantour_warnings(scantour_cli)
install(TARGETS scantour_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS install-deps.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/scantour)
