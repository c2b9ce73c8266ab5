// SPDX-License-Identifier: MIT
#include "app/cli/bench_histogram.hpp"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "app/image/image_io.hpp"

namespace fabmark::cli {
namespace {

constexpr int kWidth = 640;
constexpr int kPanel = 180;
constexpr int kBins = 60;
constexpr int kMargin = 30;

void panel(cv::Mat& out, int top, const HistogramSeries& s) {
  const cv::Scalar ink(40, 40, 40), bar(180, 110, 30);
  cv::putText(out, s.title, {10, top + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  if (s.values_ms.empty()) return;
  const auto [lo_it, hi_it] = std::minmax_element(s.values_ms.begin(), s.values_ms.end());
  const double lo = *lo_it, hi = std::max(*hi_it, lo + 1e-3);
  std::vector<int> bins(kBins, 0);
  for (double v : s.values_ms) ++bins[std::min(kBins - 1, static_cast<int>((v - lo) / (hi - lo) * kBins))];
  const int peak = *std::max_element(bins.begin(), bins.end());
  const int base = top + kPanel - kMargin, height = kPanel - 2 * kMargin;
  const double bin_px = static_cast<double>(kWidth - 2 * kMargin) / kBins;
  for (int b = 0; b < kBins; ++b) {
    const int h = bins[b] * height / std::max(peak, 1);
    const int x0 = kMargin + static_cast<int>(b * bin_px);
    cv::rectangle(out, {x0, base - h}, {kMargin + static_cast<int>((b + 1) * bin_px) - 1, base}, bar, cv::FILLED);
  }
  cv::line(out, {kMargin, base}, {kWidth - kMargin, base}, ink);
  char text[64];
  std::snprintf(text, sizeof text, "%.3f ms", lo);
  cv::putText(out, text, {kMargin, base + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  std::snprintf(text, sizeof text, "%.3f ms", hi);
  cv::putText(out, text, {kWidth - kMargin - 80, base + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  std::snprintf(text, sizeof text, "n=%zu peak=%d", s.values_ms.size(), peak);
  cv::putText(out, text, {kWidth - 160, top + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
}

}  // namespace

Status write_histograms(const std::string& path, const std::vector<HistogramSeries>& series) {
  if (series.empty()) return Status::error(ErrorCode::invalid_argument, "%s: no measurements to plot", path.c_str());
  cv::Mat out(static_cast<int>(series.size()) * kPanel, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < series.size(); ++i) panel(out, static_cast<int>(i) * kPanel, series[i]);
  return image::write_image(path, out);
}

}  // namespace fabmark::cli
