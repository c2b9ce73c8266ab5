// SPDX-License-Identifier: MIT
// The bar chart of `fabmark eval pose`, in the manner of the paper's Figs. 8 and
// 10: one bar per object-appearance case, mean with a +-1 SD whisker, for the
// reprojection error (px) and the marker position error (mm) side by side.
#pragma once

#include <opencv2/core.hpp>
#include <span>
#include <string>

namespace fabmark::cli {

struct PlotBar {
  std::string label;  // "cone-naive"
  double mean = 0, sd = 0;
};

// Draws two panels (left: `left_title`, right: `right_title`) into a BGR image.
cv::Mat draw_bar_panels(std::span<const PlotBar> left, const std::string& left_title, std::span<const PlotBar> right,
                        const std::string& right_title);

}  // namespace fabmark::cli
