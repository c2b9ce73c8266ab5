fabmark_test(markers_test
  SOURCES detector_test.cpp layout_test.cpp
  LIBS fabmark_markers)
