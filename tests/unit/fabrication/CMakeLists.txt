# SPDX-License-Identifier: MIT
fabmark_test(fabrication_test
  SOURCES layout_check_test.cpp refine_test.cpp fullcolour_test.cpp dual_fdm_test.cpp smoothing_design_test.cpp
  LIBS fabmark_fabrication fabmark_markers fabmark_geometry fabmark_image opencv_core)
fabmark_test(reimport_track_test
  SOURCES reimport_track_test.cpp
  LIBS fabmark_fabrication fabmark_sim fabmark_registration fabmark_markers fabmark_geometry opencv_core)
