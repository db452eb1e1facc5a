find_package(benchmark REQUIRED)

add_executable(headstart_bench_planner planner_bench.cpp)
headstart_target_settings(headstart_bench_planner)
target_link_libraries(headstart_bench_planner PRIVATE headstart benchmark::benchmark fmt::fmt)
