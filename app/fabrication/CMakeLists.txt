# SPDX-License-Identifier: MIT
# fabrication: printable files with the markers in them (full colour, dual FDM).
add_library(fabmark_fabrication
  export_options.cpp
  marker_paint.cpp
  layout_check.cpp
  refine.cpp
  texture_atlas.cpp
  textured_obj.cpp
  print_report.cpp
  exporter.cpp
  planar_region.cpp
  inlay_bodies.cpp
  zip_writer.cpp
  threemf.cpp
  smoothing_design.cpp
)
target_link_libraries(fabmark_fabrication PUBLIC fabmark_markers fabmark_geometry fabmark_image opencv_core
                      PRIVATE opencv_imgproc fabmark_warnings)
