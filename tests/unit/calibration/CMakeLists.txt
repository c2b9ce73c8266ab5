fabmark_test(calibration_test
  SOURCES opencv_reference.cpp chessboard_detector_test.cpp opencv_comparison_test.cpp
  LIBS fabmark_calibration fabmark_image)
