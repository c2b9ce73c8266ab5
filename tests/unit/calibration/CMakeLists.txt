fabmark_test(calibration_test
  SOURCES opencv_reference.cpp board_renderer.cpp synthetic_rig.cpp chessboard_detector_test.cpp
          opencv_comparison_test.cpp synthetic_calibration_test.cpp
  LIBS fabmark_calibration fabmark_image)
