// SPDX-License-Identifier: MIT
#include "app/cli/error_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace fabmark::cli {

cv::Mat plot_error_series(const std::vector<PlotSeries>& series, const std::string& title, const std::string& y_label) {
  constexpr int kW = 900, kH = 560, kLeft = 70, kRight = 230, kTop = 40, kBottom = 50;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  std::size_t n = 1;
  double y_max = 1;
  for (const auto& s : series) {
    n = std::max(n, s.values.size());
    for (double v : s.values) y_max = std::max(y_max, v);
  }
  y_max = std::ceil(y_max / 5.0) * 5.0;
  const int pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  auto to_px = [&](double i, double v) {
    const double x = kLeft + (n > 1 ? i / static_cast<double>(n - 1) : 0.5) * pw;
    return cv::Point(static_cast<int>(x), static_cast<int>(kTop + ph - v / y_max * ph));
  };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  for (int k = 0; k <= 5; ++k) {
    const double v = y_max * k / 5.0;
    cv::line(img, to_px(0, v), to_px(static_cast<double>(n - 1), v), grey, 1);
    char label[32];
    std::snprintf(label, sizeof label, "%.0f", v);
    cv::putText(img, label, to_px(0, v) + cv::Point(-40, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < n; ++i) {
    char label[32];
    std::snprintf(label, sizeof label, "%zu", i + 1);
    cv::putText(img, label, to_px(static_cast<double>(i), 0) + cv::Point(-5, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, black,
                1, cv::LINE_AA);
  }
  cv::rectangle(img, cv::Point(kLeft, kTop), cv::Point(kLeft + pw, kTop + ph), black, 1);
  cv::putText(img, title, cv::Point(kLeft, 25), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, "iteration", cv::Point(kLeft + pw / 2 - 30, kH - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(img, y_label, cv::Point(5, kTop - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const auto& ser = series[s];
    for (std::size_t i = 0; i + 1 < ser.values.size(); ++i) {
      const cv::Point a = to_px(static_cast<double>(i), ser.values[i]);
      const cv::Point b = to_px(static_cast<double>(i + 1), ser.values[i + 1]);
      if (ser.dashed) {
        for (int k = 0; k < 8; k += 2)
          cv::line(img, a + (b - a) * k / 8, a + (b - a) * (k + 1) / 8, ser.colour, ser.thickness, cv::LINE_AA);
      } else {
        cv::line(img, a, b, ser.colour, ser.thickness, cv::LINE_AA);
      }
    }
    for (std::size_t i = 0; i < ser.values.size(); ++i) {
      cv::circle(img, to_px(static_cast<double>(i), ser.values[i]), 3, ser.colour, cv::FILLED, cv::LINE_AA);
    }
    const cv::Point l(kLeft + pw + 15, kTop + 20 + 22 * static_cast<int>(s));
    cv::line(img, l, l + cv::Point(25, 0), ser.colour, 2, cv::LINE_AA);
    cv::putText(img, ser.label, l + cv::Point(32, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace fabmark::cli
