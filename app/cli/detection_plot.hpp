// SPDX-License-Identifier: MIT
// The picture of `fabmark eval detection`: detection rate (0-100 %) against the
// marker's tilt (0-90 degrees), one line per surface, with the 90 % line the
// "largest tilt" table is read against and the 60 and 70 degree marks.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace fabmark::cli {

struct DetectionCurve {
  std::string label;             // "flat", "sphere_r35"
  std::vector<double> tilt_deg;  // x
  std::vector<double> rate;      // 0..1, one per tilt
};

cv::Mat draw_detection_curves(const std::vector<DetectionCurve>& curves, const std::string& title);

}  // namespace fabmark::cli
