// SPDX-License-Identifier: MIT
// Chessboard inner-corner detection without OpenCV's calib3d: a short pipeline
// of named stages (normalise -> dark quads under several binarisations -> grid
// of linked quads -> sub-pixel refinement -> geometric check). The corner order
// is documented in chessboard_grid.hpp and board.hpp.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "app/calibration/board.hpp"
#include "platform/status.hpp"

namespace fabmark::calibration {

struct DetectorOptions {
  // cv::cornerSubPix half-window: (11, 11) searches 23 x 23 pixels, as OpenCV's
  // stereo_calib sample does. It is shrunk on boards whose squares are too small
  // for it, so the window never reaches a neighbouring corner's far side.
  int subpix_half_window = 11;
  int subpix_iterations = 30;
  double subpix_epsilon = 0.01;
};

// Corners of a board with `size` inner corners in `image` (8-bit grey or BGR),
// in detector order. `name` (a file name) prefixes every message. Fails with
// not_found when no complete grid of exactly that size is seen.
Result<std::vector<Eigen::Vector2d>> find_chessboard(const cv::Mat& image, BoardSize size,
                                                     const DetectorOptions& options, const std::string& name);

}  // namespace fabmark::calibration
