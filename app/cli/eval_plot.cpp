// SPDX-License-Identifier: MIT
#include "app/cli/eval_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace fabmark::cli {
namespace {

constexpr int kPanelWidth = 560, kHeight = 520, kMarginLeft = 60, kMarginBottom = 150, kMarginTop = 50;

// A "nice" axis maximum: 1, 2 or 5 times a power of ten above the data.
double axis_max(std::span<const PlotBar> bars) {
  double top = 0;
  for (const auto& b : bars) top = std::max(top, b.mean + b.sd);
  if (top <= 0) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(top)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= top) return m * p;
  return 10 * p;
}

void panel(cv::Mat& img, int x0, std::span<const PlotBar> bars, const std::string& title) {
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200), bar(180, 120, 40);
  const int plot_w = kPanelWidth - kMarginLeft - 20, plot_h = kHeight - kMarginTop - kMarginBottom;
  const int ox = x0 + kMarginLeft, oy = kMarginTop + plot_h;
  const double top = axis_max(bars);
  cv::putText(img, title, {x0 + kMarginLeft, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  for (int k = 0; k <= 5; ++k) {
    const int y = oy - plot_h * k / 5;
    cv::line(img, {ox, y}, {ox + plot_w, y}, grey, 1);
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", top * k / 5);
    cv::putText(img, text, {x0 + 8, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
  }
  cv::line(img, {ox, oy}, {ox, oy - plot_h}, black, 1);
  cv::line(img, {ox, oy}, {ox + plot_w, oy}, black, 1);
  const int n = static_cast<int>(bars.size());
  if (n == 0) return;
  const int slot = plot_w / n, width = std::max(6, slot * 3 / 5);
  for (int i = 0; i < n; ++i) {
    const auto& b = bars[static_cast<std::size_t>(i)];
    const int cx = ox + slot * i + slot / 2;
    const int h = static_cast<int>(std::lround(plot_h * b.mean / top));
    cv::rectangle(img, cv::Rect(cx - width / 2, oy - h, width, h), bar, cv::FILLED);
    const int y_hi = oy - static_cast<int>(std::lround(plot_h * std::min(top, b.mean + b.sd) / top));
    const int y_lo = oy - static_cast<int>(std::lround(plot_h * std::max(0.0, b.mean - b.sd) / top));
    cv::line(img, {cx, y_hi}, {cx, y_lo}, black, 1);
    cv::line(img, {cx - 5, y_hi}, {cx + 5, y_hi}, black, 1);
    cv::line(img, {cx - 5, y_lo}, {cx + 5, y_lo}, black, 1);
    char value[32];
    std::snprintf(value, sizeof value, "%.2f", b.mean);
    cv::putText(img, value, {cx - 16, oy - h - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
    // Labels run down at an angle so long case names fit under narrow bars.
    cv::Mat label(24, 150, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, b.label, {2, 17}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_CLOCKWISE);
    const cv::Rect dst(cx - 12, oy + 6, rotated.cols, std::min(rotated.rows, kMarginBottom - 8));
    if ((dst & cv::Rect(0, 0, img.cols, img.rows)) == dst)
      rotated(cv::Rect(0, 0, dst.width, dst.height)).copyTo(img(dst));
  }
}

}  // namespace

cv::Mat draw_bar_panels(std::span<const PlotBar> left, const std::string& left_title, std::span<const PlotBar> right,
                        const std::string& right_title) {
  cv::Mat img(kHeight, 2 * kPanelWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  panel(img, 0, left, left_title);
  panel(img, kPanelWidth, right, right_title);
  return img;
}

}  // namespace fabmark::cli
