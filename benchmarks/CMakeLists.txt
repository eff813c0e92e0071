find_package(benchmark REQUIRED)

add_executable(bench_intake bench_intake.cpp)
target_link_libraries(bench_intake PRIVATE scantour::scantour benchmark::benchmark)
scantour_warnings(bench_intake)
