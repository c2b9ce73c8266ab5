# SPDX-License-Identifier: MIT
# The synthetic procam rig of these tests, the compensation stage's test and the
# compensation benchmark: compiled once, not once per binary.
add_library(fabmark_test_synthetic_rig STATIC synthetic_rig.cpp)
target_link_libraries(fabmark_test_synthetic_rig PUBLIC fabmark_compensation fabmark_sim_rgb PRIVATE fabmark_warnings)
fabmark_test(compensation_test
  SOURCES gray_code_test.cpp colour_mixing_test.cpp compensator_test.cpp surface_texture_test.cpp
  LIBS fabmark_test_synthetic_rig opencv_imgproc)
# The step kernel's vector paths (SSE2/AVX2 on x86-64, NEON on arm64) against the
# single-lane reference, bit for bit: a binary of its own so CI runs it on arm64.
fabmark_test(step_kernel_test SOURCES step_kernel_test.cpp LIBS fabmark_compensation EMULATED_IN_CI)
# Its own binary: it replaces the global operator new to count allocations.
fabmark_test(compensation_alloc_test
  SOURCES compensator_alloc_test.cpp
  LIBS fabmark_test_synthetic_rig)
fabmark_test(image_texture_test
  SOURCES image_texture_test.cpp
  LIBS fabmark_compensation fabmark_image)
# Its own binary: it links the process-wide allocation counter.
fabmark_test(image_texture_alloc_test
  SOURCES image_texture_alloc_test.cpp
  LIBS fabmark_compensation fabmark_image fabmark_allocation_counter)
