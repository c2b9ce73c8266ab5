# SPDX-License-Identifier: MIT
# calibration: chessboard detection, Zhang intrinsics, stereo extrinsics, rig files.
add_library(fabmark_calibration
  board.cpp
  chessboard_quads.cpp
  chessboard_grid.cpp
  chessboard_checks.cpp
  chessboard_detector.cpp
  homography.cpp
  zhang_init.cpp
  bundle.cpp
  camera_calibration.cpp
  stereo_calibration.cpp
  projector_calibration.cpp
  residual_overlay.cpp
)
target_link_libraries(fabmark_calibration PUBLIC fabmark_geometry fabmark_image fabmark_compensation opencv_imgproc Eigen3::Eigen
                      PRIVATE fabmark_warnings)
