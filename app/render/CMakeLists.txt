# SPDX-License-Identifier: MIT
# render: the object at a pose from a camera's or the projector's view (surface
# points, normals, printed albedo). The appliance renders its compensation target
# with it; the virtual rig renders its world with it.
add_library(fabmark_render scene_object.cpp surface_renderer.cpp)
target_link_libraries(fabmark_render PUBLIC fabmark_markers fabmark_geometry Eigen3::Eigen opencv_core
                      PRIVATE fabmark_warnings)
