# SPDX-License-Identifier: MIT
# markers: marker appearance, layouts, the detector.
add_library(fabmark_markers
  marker_geometry.cpp
  layout.cpp
  layout_io.cpp
  paper_objects.cpp
  flatness.cpp
  spread.cpp
  marker_chart.cpp
  detector.cpp
  fixed_imgproc.cpp
)
# fabmark_rig for the one YAML reader (app/rig/yaml_file.hpp).
target_link_libraries(fabmark_markers PUBLIC fabmark_geometry opencv_core opencv_imgproc Eigen3::Eigen
                      PRIVATE fabmark_rig fabmark_warnings)
