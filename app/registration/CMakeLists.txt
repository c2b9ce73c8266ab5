# SPDX-License-Identifier: MIT
# registration: stereo measurement of markers, identification by inter-marker
# distances, pose fit and refinement, tracking.
add_library(fabmark_registration
  stereo_matching.cpp
  identification.cpp
  pose_refinement.cpp
  pose_steps.cpp
  motion_prior.cpp
  registration.cpp
  objects_registration.cpp
)
target_link_libraries(fabmark_registration PUBLIC fabmark_markers fabmark_geometry Eigen3::Eigen PRIVATE fabmark_warnings)
