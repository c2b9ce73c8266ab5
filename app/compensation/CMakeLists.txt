# SPDX-License-Identifier: MIT
# compensation: Gray code, V/E calibration, the closed loop (paper section 3.4).
add_library(fabmark_compensation
  gray_code.cpp
  pixel_map.cpp
  colour_mixing.cpp
  calibration_files.cpp
  reflectance_atlas.cpp
  compensator.cpp
  step_kernel.cpp
  target_appearance.cpp
  surface_texture.cpp
  mip_pyramid.cpp
  texture_file.cpp
  texture_library.cpp
  triangle_uvs.cpp
)
# The step's vector and single-lane paths must agree bit for bit, on every target:
# no fused multiply-adds (which aarch64 compilers would otherwise form in one path
# and not the other).
set_source_files_properties(step_kernel.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# x86-64: the same kernel with 8-lane vectors, in its own file built for AVX2 and
# chosen at run time (kernel::best_path()); the default build stays baseline x86-64.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(fabmark_compensation PRIVATE step_kernel_avx2.cpp)
  set_source_files_properties(step_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
  target_compile_definitions(fabmark_compensation PRIVATE FABMARK_HAVE_AVX2_KERNEL=1)
endif()
target_link_libraries(fabmark_compensation PUBLIC fabmark_geometry opencv_core Eigen3::Eigen PRIVATE fabmark_image fabmark_warnings)

# The virtual rig's RGB capture (app/sim), built here until app/sim has its own
# library, so this branch never edits app/sim/CMakeLists.txt.
add_library(fabmark_sim_rgb ../sim/rgb_capture.cpp ../sim/sim_rgb_camera.cpp ../sim/calibration_rig.cpp)
target_link_libraries(fabmark_sim_rgb PUBLIC fabmark_sim fabmark_geometry opencv_core Eigen3::Eigen PRIVATE opencv_imgproc fabmark_warnings)
