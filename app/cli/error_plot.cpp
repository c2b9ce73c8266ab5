// SPDX-License-Identifier: MIT
#include "app/cli/error_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace fabmark::cli {

namespace {

// A line from a to b, dashed in 8-pixel dashes if asked (whatever its length).
void draw_segment(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness, bool dashed) {
  if (!dashed) {
    cv::line(img, a, b, colour, thickness, cv::LINE_AA);
    return;
  }
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const int pieces = std::max(1, static_cast<int>(length / 8.0));
  for (int k = 0; k < pieces; k += 2) {
    const cv::Point p = a + (b - a) * k / pieces, q = a + (b - a) * (k + 1) / pieces;
    cv::line(img, p, q, colour, thickness, cv::LINE_AA);
  }
}

}  // namespace

// Errors fall by an order of magnitude in the first iteration and then by tenths
// of a level, so the y axis is logarithmic: both the first iteration and the
// approach to the floor stay readable.
cv::Mat plot_error_series(const std::vector<PlotSeries>& series, const std::string& title, const std::string& y_label) {
  constexpr int kW = 960, kH = 600, kLeft = 70, kRight = 260, kTop = 56, kBottom = 50;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  std::size_t n = 1;
  double lo = 1e30, hi = 1e-30;
  for (const auto& s : series) {
    n = std::max(n, s.values.size());
    for (double v : s.values) {
      if (!(v > 0) || !std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (hi < lo) lo = 1, hi = 10;  // nothing positive to show
  // Axis ends on the 1-2-5 ladder around the data.
  const double ladder[] = {1, 2, 5};
  auto below = [&](double v) {
    const double decade = std::pow(10.0, std::floor(std::log10(v)));
    double best = decade;
    for (double m : ladder)
      if (m * decade <= v) best = m * decade;
    return best;
  };
  auto above = [&](double v) {
    const double decade = std::pow(10.0, std::floor(std::log10(v)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (m * decade >= v) return m * decade;
    return 10 * decade;
  };
  const double y0 = below(lo), y1 = std::max(above(hi), y0 * 2);
  const double l0 = std::log10(y0), l1 = std::log10(y1);
  const int pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  auto to_px = [&](double i, double v) {
    const double x = kLeft + (n > 1 ? i / static_cast<double>(n - 1) : 0.5) * pw;
    const double y = (std::log10(std::clamp(v, y0, y1)) - l0) / (l1 - l0);
    return cv::Point(static_cast<int>(x), static_cast<int>(kTop + ph - y * ph));
  };
  const cv::Scalar grey(215, 215, 215), black(0, 0, 0);
  for (double decade = std::pow(10.0, std::floor(l0)); decade <= y1; decade *= 10) {
    for (double m : ladder) {
      const double v = m * decade;
      if (v < y0 * 0.999 || v > y1 * 1.001) continue;
      cv::line(img, to_px(0, v), to_px(static_cast<double>(n - 1), v), grey, 1);
      char label[32];
      std::snprintf(label, sizeof label, "%g", v);
      cv::putText(img, label, to_px(0, v) + cv::Point(-45, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    char label[32];
    std::snprintf(label, sizeof label, "%zu", i + 1);
    cv::putText(img, label, to_px(static_cast<double>(i), y0) + cv::Point(-5, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                black, 1, cv::LINE_AA);
  }
  cv::rectangle(img, cv::Point(kLeft, kTop), cv::Point(kLeft + pw, kTop + ph), black, 1);
  cv::putText(img, title, cv::Point(kLeft, 24), cv::FONT_HERSHEY_SIMPLEX, 0.65, black, 1, cv::LINE_AA);
  cv::putText(img, y_label + " (log scale)", cv::Point(kLeft, kTop - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
              cv::LINE_AA);
  cv::putText(img, "iteration", cv::Point(kLeft + pw / 2 - 30, kH - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const auto& ser = series[s];
    for (std::size_t i = 0; i + 1 < ser.values.size(); ++i)
      draw_segment(img, to_px(static_cast<double>(i), ser.values[i]),
                   to_px(static_cast<double>(i + 1), ser.values[i + 1]), ser.colour, ser.thickness, ser.dashed);
    for (std::size_t i = 0; i < ser.values.size(); ++i)
      cv::circle(img, to_px(static_cast<double>(i), ser.values[i]), ser.thickness + 1, ser.colour, cv::FILLED,
                 cv::LINE_AA);
    // The legend shows each series' own stroke: colour, thickness and dashes.
    const cv::Point l(kLeft + pw + 15, kTop + 12 + 24 * static_cast<int>(s));
    draw_segment(img, l, l + cv::Point(34, 0), ser.colour, ser.thickness, ser.dashed);
    cv::putText(img, ser.label, l + cv::Point(42, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace fabmark::cli
