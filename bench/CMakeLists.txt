find_package(benchmark REQUIRED)
add_executable(bench_step bench_step.cpp)
target_link_libraries(bench_step PRIVATE multilift benchmark::benchmark)
