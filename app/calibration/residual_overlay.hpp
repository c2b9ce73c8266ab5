// SPDX-License-Identifier: MIT
// Report images for a calibration: the detected corners of one view and their
// reprojection residuals drawn over the photo, so a person can see at a glance
// whether a view is good (short random vectors), shifted (long parallel ones)
// or mis-detected (a wild corner). Drawn with imgproc only.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "app/calibration/board.hpp"

namespace fabmark::calibration {

struct OverlayStyle {
  double residual_scale = 20;  // residual vectors are drawn this many times longer
};

// BGR copy of `image` (grey or BGR) with: the grid's rows joined in detector
// order, corner 0 ringed (so the order is visible), each corner as a green dot
// and its residual (projected - detected) as a red line from the corner.
// `residuals` may be empty (detection only).
cv::Mat draw_residuals(const cv::Mat& image, BoardSize size, const std::vector<Eigen::Vector2d>& corners,
                       const std::vector<Eigen::Vector2d>& residuals, const OverlayStyle& style);

}  // namespace fabmark::calibration
