# SPDX-License-Identifier: MIT
# v4l2: cameras through Video4Linux2 mmap streaming.
add_library(fabmark_driver_v4l2 v4l2_camera.cpp v4l2_controls.cpp v4l2_format.cpp v4l2_discovery.cpp)
target_link_libraries(fabmark_driver_v4l2 PUBLIC fabmark_hal fabmark_driver_sys PRIVATE fabmark_warnings)
