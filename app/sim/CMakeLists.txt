# SPDX-License-Identifier: MIT
# sim: the virtual rig, a HAL implementation that renders what the rig would see.
add_library(fabmark_sim
  ir_imager.cpp
  motion_blur.cpp
  projector_defocus.cpp
  virtual_rig.cpp
  default_scene.cpp
  sim_devices.cpp
  frame_slots.cpp
  scene_file.cpp
  board_scene.cpp
  printed_surface.cpp
  inlaid_print.cpp
  occluder.cpp
)
target_link_libraries(fabmark_sim PUBLIC fabmark_render fabmark_rig fabmark_markers fabmark_geometry fabmark_hal opencv_core
                      PRIVATE fabmark_compensation fabmark_image opencv_imgproc fabmark_warnings)
