# SPDX-License-Identifier: MIT
# Google Benchmark binaries: each headline speed number has one here.
find_package(benchmark REQUIRED)

add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE fabmark_sim benchmark::benchmark_main fabmark_warnings)

add_executable(compensation_bench compensation_bench.cpp)
target_link_libraries(compensation_bench PRIVATE fabmark_test_synthetic_rig fabmark_sim benchmark::benchmark_main fabmark_warnings)

# Registration (detect + stereo + identify + pose) against AprilTag 3 when the
# library is installed (Debian: libapriltag-dev).
find_library(APRILTAG_LIBRARY apriltag)
find_path(APRILTAG_INCLUDE_DIR apriltag.h PATH_SUFFIXES apriltag)
add_executable(registration_bench registration_bench.cpp $<TARGET_OBJECTS:fabmark_allocation_counter>)
target_link_libraries(registration_bench PRIVATE fabmark_registration fabmark_sim benchmark::benchmark_main
                                                 fabmark_warnings)
if(APRILTAG_LIBRARY AND APRILTAG_INCLUDE_DIR)
  target_include_directories(registration_bench SYSTEM PRIVATE ${APRILTAG_INCLUDE_DIR})
  target_link_libraries(registration_bench PRIVATE ${APRILTAG_LIBRARY})
  target_compile_definitions(registration_bench PRIVATE FABMARK_HAVE_APRILTAG)
endif()

# Genetic placement: fitness evaluations per second of the fast validity model,
# the indexed rival search against the plain one in the same process.
add_executable(placement_bench placement_bench.cpp)
target_link_libraries(placement_bench PRIVATE fabmark_placement fabmark_sim benchmark::benchmark_main fabmark_warnings)

# The control page's thumbnails on the frame path, against copying the frame whole.
add_executable(live_view_bench live_view_bench.cpp)
target_link_libraries(live_view_bench PRIVATE fabmark_pipeline benchmark::benchmark_main fabmark_warnings)
