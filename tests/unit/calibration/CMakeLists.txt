# SPDX-License-Identifier: MIT
# calibration: detector and calibration against OpenCV 4.6 on its sample stereo
# images, synthetic rendered boards with a known truth, rig files, the CLI.
fabmark_test(calibration_test
  SOURCES opencv_reference.cpp board_renderer.cpp synthetic_rig.cpp chessboard_detector_test.cpp
          opencv_comparison_test.cpp synthetic_calibration_test.cpp cli_calibrate_test.cpp
          zhang_bundle_test.cpp projector_calibration_test.cpp
          ${PROJECT_SOURCE_DIR}/app/cli/cmd_calibrate.cpp ${PROJECT_SOURCE_DIR}/app/cli/cmd_calibrate_projector.cpp
  LIBS fabmark_calibration fabmark_image fabmark_cli_args fabmark_rig)
