// SPDX-License-Identifier: MIT
#include "app/cli/detection_plot.hpp"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace fabmark::cli {

cv::Mat draw_detection_curves(const std::vector<DetectionCurve>& curves, const std::string& title) {
  constexpr int kW = 900, kH = 560, kLeft = 70, kRight = 190, kTop = 50, kBottom = 50;
  const int pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto to_px = [&](double tilt, double rate) {
    return cv::Point(kLeft + static_cast<int>(std::clamp(tilt, 0.0, 90.0) / 90.0 * pw),
                     kTop + ph - static_cast<int>(std::clamp(rate, 0.0, 1.0) * ph));
  };
  const cv::Scalar grey(215, 215, 215), black(0, 0, 0), target(120, 120, 255);
  char label[32];
  for (int t = 0; t <= 90; t += 10) {
    cv::line(img, to_px(t, 0), to_px(t, 1), grey, 1);
    std::snprintf(label, sizeof label, "%d", t);
    cv::putText(img, label, to_px(t, 0) + cv::Point(-8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  for (int r = 0; r <= 100; r += 20) {
    cv::line(img, to_px(0, r / 100.0), to_px(90, r / 100.0), grey, 1);
    std::snprintf(label, sizeof label, "%d%%", r);
    cv::putText(img, label, to_px(0, r / 100.0) + cv::Point(-48, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
  }
  cv::line(img, to_px(0, 0.9), to_px(90, 0.9), target, 1, cv::LINE_AA);  // the table's 90 % criterion
  for (const int t : {60, 70}) cv::line(img, to_px(t, 0), to_px(t, 1), target, 1, cv::LINE_AA);
  cv::rectangle(img, to_px(0, 1), to_px(90, 0), black, 1);
  cv::putText(img, title, cv::Point(kLeft, 28), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, "tilt from the camera, degrees", cv::Point(kLeft + pw / 2 - 110, kH - 12), cv::FONT_HERSHEY_SIMPLEX,
              0.5, black, 1, cv::LINE_AA);
  const cv::Scalar colours[] = {{200, 80, 20}, {30, 150, 30}, {20, 20, 200}, {150, 40, 150}, {20, 140, 200}};
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const cv::Scalar colour = colours[c % std::size(colours)];
    const auto& curve = curves[c];
    for (std::size_t i = 0; i + 1 < curve.rate.size() && i + 1 < curve.tilt_deg.size(); ++i)
      cv::line(img, to_px(curve.tilt_deg[i], curve.rate[i]), to_px(curve.tilt_deg[i + 1], curve.rate[i + 1]), colour, 2,
               cv::LINE_AA);
    for (std::size_t i = 0; i < curve.rate.size() && i < curve.tilt_deg.size(); ++i)
      cv::circle(img, to_px(curve.tilt_deg[i], curve.rate[i]), 3, colour, cv::FILLED, cv::LINE_AA);
    const cv::Point l(kLeft + pw + 15, kTop + 12 + 24 * static_cast<int>(c));
    cv::line(img, l, l + cv::Point(30, 0), colour, 2, cv::LINE_AA);
    cv::putText(img, curve.label, l + cv::Point(38, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace fabmark::cli
