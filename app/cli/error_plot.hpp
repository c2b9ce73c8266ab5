// SPDX-License-Identifier: MIT
// A line plot of error against iteration, drawn with OpenCV's imgproc, for the
// `eval` commands' PNG output: one polyline per series, a legend, labelled axes.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace fabmark::cli {

struct PlotSeries {
  std::string label;
  std::vector<double> values;  // one per iteration, from iteration 1
  cv::Scalar colour;           // BGR
  bool dashed = false;
  int thickness = 2;
};

cv::Mat plot_error_series(const std::vector<PlotSeries>& series, const std::string& title, const std::string& y_label);

}  // namespace fabmark::cli
