# SPDX-License-Identifier: MIT
# compensation: Gray code, V/E calibration, the closed loop (paper section 3.4).
add_library(fabmark_compensation
  gray_code.cpp
  pixel_map.cpp
  colour_mixing.cpp
  calibration_files.cpp
  reflectance_atlas.cpp
  compensator.cpp
  target_appearance.cpp
)
target_link_libraries(fabmark_compensation PUBLIC fabmark_geometry opencv_core Eigen3::Eigen PRIVATE fabmark_warnings)

# The virtual rig's RGB capture (app/sim), built here until app/sim has its own
# library, so this branch never edits app/sim/CMakeLists.txt.
add_library(fabmark_sim_rgb ../sim/rgb_capture.cpp)
target_link_libraries(fabmark_sim_rgb PUBLIC fabmark_geometry opencv_core Eigen3::Eigen PRIVATE fabmark_warnings)
