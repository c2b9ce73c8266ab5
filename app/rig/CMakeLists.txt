# SPDX-License-Identifier: MIT
# rig: the one rig file (calibration, projector, radiometry, devices, virtual world)
# and the one YAML opener every fabmark file goes through.
add_library(fabmark_rig yaml_file.cpp rig_file.cpp rig_camera_io.cpp rig_devices_io.cpp virtual_world_io.cpp
                        virtual_world.cpp)
target_link_libraries(fabmark_rig PUBLIC fabmark_geometry fabmark_hal fabmark_platform opencv_core Eigen3::Eigen
                      PRIVATE fabmark_warnings)
