find_package(benchmark REQUIRED)

add_executable(bench_intake bench_intake.cpp)
target_link_libraries(bench_intake PRIVATE scantour::scantour benchmark::benchmark)
scantour_warnings(bench_intake)

add_executable(bench_visibility bench_visibility.cpp)
target_link_libraries(bench_visibility PRIVATE scantour::scantour nlohmann_json::nlohmann_json Threads::Threads)
scantour_warnings(bench_visibility)
