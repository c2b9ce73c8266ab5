# SPDX-License-Identifier: MIT
# calibration: chessboard detection, Zhang intrinsics, stereo extrinsics, rig files.
add_library(fabmark_calibration
  board.cpp
  chessboard_quads.cpp
  chessboard_grid.cpp
  chessboard_detector.cpp
)
target_link_libraries(fabmark_calibration PUBLIC fabmark_geometry fabmark_image opencv_imgproc Eigen3::Eigen
                      PRIVATE fabmark_warnings)
