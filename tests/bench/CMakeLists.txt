# SPDX-License-Identifier: MIT
# Google Benchmark binaries: each headline speed number has one here.
find_package(benchmark REQUIRED)

add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE fabmark_sim benchmark::benchmark_main fabmark_warnings)

add_executable(compensation_bench compensation_bench.cpp)
target_link_libraries(compensation_bench PRIVATE fabmark_compensation fabmark_sim fabmark_sim_rgb benchmark::benchmark_main fabmark_warnings)
