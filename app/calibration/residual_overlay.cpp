// SPDX-License-Identifier: MIT
#include "app/calibration/residual_overlay.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fabmark::calibration {
namespace {

// Fixed-point drawing (shift 4 = 1/16 px) keeps sub-pixel positions visible.
constexpr int kShift = 4;
constexpr double kOne = 1 << kShift;

cv::Point fixed(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * kOne)), static_cast<int>(std::lround(p.y() * kOne))};
}

}  // namespace

cv::Mat draw_residuals(const cv::Mat& image, BoardSize size, const std::vector<Eigen::Vector2d>& corners,
                       const std::vector<Eigen::Vector2d>& residuals, const OverlayStyle& style) {
  cv::Mat out;
  if (image.channels() == 1) {
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  } else {
    out = image.clone();
  }
  const cv::Scalar row_colour(255, 160, 0), corner_colour(0, 200, 0), residual_colour(0, 0, 255),
      origin_colour(0, 255, 255);
  for (int j = 0; j < size.rows; ++j) {
    for (int i = 0; i + 1 < size.columns; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * size.columns + i);
      if (k + 1 < corners.size())
        cv::line(out, fixed(corners[k]), fixed(corners[k + 1]), row_colour, 1, cv::LINE_AA, kShift);
    }
  }
  if (!corners.empty())
    cv::circle(out, fixed(corners[0]), static_cast<int>(6 * kOne), origin_colour, 2, cv::LINE_AA, kShift);
  for (std::size_t k = 0; k < corners.size(); ++k) {
    cv::circle(out, fixed(corners[k]), static_cast<int>(2 * kOne), corner_colour, -1, cv::LINE_AA, kShift);
    if (k < residuals.size() && residuals[k].allFinite()) {
      cv::line(out, fixed(corners[k]), fixed(corners[k] + style.residual_scale * residuals[k]), residual_colour, 1,
               cv::LINE_AA, kShift);
    }
  }
  return out;
}

}  // namespace fabmark::calibration
