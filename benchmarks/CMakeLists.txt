find_package(benchmark REQUIRED)

# Every benchmark writes its files through io::OutputSet (bench_common.hpp: write_result) and
# runs its loops over independent items on core/parallel.hpp's parallel_for.

add_executable(bench_intake bench_intake.cpp)
target_link_libraries(bench_intake PRIVATE scantour::scantour nlohmann_json::nlohmann_json benchmark::benchmark)
scantour_warnings(bench_intake)

add_executable(bench_visibility bench_visibility.cpp)
target_link_libraries(bench_visibility PRIVATE scantour::scantour nlohmann_json::nlohmann_json)
scantour_warnings(bench_visibility)

add_executable(bench_path bench_path.cpp)
target_link_libraries(bench_path PRIVATE scantour::scantour nlohmann_json::nlohmann_json)
target_compile_definitions(bench_path PRIVATE SCANTOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
scantour_warnings(bench_path)

add_executable(bench_tour bench_tour.cpp)
target_link_libraries(bench_tour PRIVATE scantour::scantour_tour scantour::scantour_io nlohmann_json::nlohmann_json)
scantour_warnings(bench_tour)

add_executable(bench_sparse bench_sparse.cpp)
target_link_libraries(bench_sparse PRIVATE scantour::scantour_tour scantour::scantour_io nlohmann_json::nlohmann_json)
scantour_warnings(bench_sparse)

add_executable(bench_plan bench_plan.cpp)
target_link_libraries(bench_plan PRIVATE scantour::scantour nlohmann_json::nlohmann_json)
target_compile_definitions(bench_plan PRIVATE SCANTOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
scantour_warnings(bench_plan)

add_executable(bench_revisit bench_revisit.cpp)
target_link_libraries(bench_revisit PRIVATE scantour::scantour nlohmann_json::nlohmann_json)
scantour_warnings(bench_revisit)

add_executable(bench_revisit_order bench_revisit_order.cpp)
target_link_libraries(bench_revisit_order PRIVATE scantour::scantour nlohmann_json::nlohmann_json)
scantour_warnings(bench_revisit_order)

# `scantour solve` as a user runs it, on the public instances of benchmarks/instances/.
add_executable(bench_solve bench_solve.cpp)
target_link_libraries(bench_solve PRIVATE scantour::scantour_io nlohmann_json::nlohmann_json)
target_compile_definitions(bench_solve PRIVATE SCANTOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               SCANTOUR_CLI="$<TARGET_FILE:scantour_cli>")
add_dependencies(bench_solve scantour_cli)
scantour_warnings(bench_solve)

add_executable(bench_district bench_district.cpp)
target_link_libraries(bench_district PRIVATE scantour::scantour_io nlohmann_json::nlohmann_json)
target_compile_definitions(bench_district PRIVATE SCANTOUR_CLI="$<TARGET_FILE:scantour_cli>")
add_dependencies(bench_district scantour_cli)
scantour_warnings(bench_district)

# The map stage (everything before the tour) on synthetic districts, stage by stage.
add_executable(bench_map_district bench_map_district.cpp)
target_link_libraries(bench_map_district PRIVATE scantour::scantour nlohmann_json::nlohmann_json)
scantour_warnings(bench_map_district)

add_executable(bench_campaign bench_campaign.cpp)
target_link_libraries(bench_campaign PRIVATE scantour::scantour nlohmann_json::nlohmann_json)
target_compile_definitions(bench_campaign PRIVATE SCANTOUR_CLI="$<TARGET_FILE:scantour_cli>")
scantour_warnings(bench_campaign)

# The older covering bound and the LP bound side by side on GTSP-LIB (internal headers of
# src/tour, like the unit tests).
add_executable(bench_lp_bound bench_lp_bound.cpp)
target_link_libraries(bench_lp_bound PRIVATE scantour::scantour_tour scantour::scantour_io nlohmann_json::nlohmann_json)
target_compile_definitions(bench_lp_bound PRIVATE SCANTOUR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
scantour_warnings(bench_lp_bound)
