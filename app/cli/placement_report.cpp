// SPDX-License-Identifier: MIT
#include "app/cli/placement_report.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace fabmark::cli {
namespace {

const cv::Scalar kOrange(30, 140, 240), kBlack(0, 0, 0), kGrey(200, 200, 200), kGreen(60, 170, 60), kRed(60, 60, 220),
    kBlue(200, 110, 40);

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, kBlack, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat draw_viewpoint_maps(const std::vector<ViewpointPanel>& panels) {
  constexpr int kW = 520, kH = 300, kLeft = 50, kTop = 40, kPlotW = 440, kPlotH = 210;
  const int columns = std::min<int>(3, static_cast<int>(panels.size()));
  const int rows = (static_cast<int>(panels.size()) + columns - 1) / std::max(1, columns);
  cv::Mat img(std::max(1, rows) * kH + 30, std::max(1, columns) * kW, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const auto& panel = panels[p];
    const cv::Point origin(static_cast<int>(p % 3) * kW + kLeft, static_cast<int>(p / 3) * kH + kTop);
    double el_min = 1e9, el_max = -1e9;
    for (const auto& v : panel.views)
      el_min = std::min(el_min, v.elevation_rad), el_max = std::max(el_max, v.elevation_rad);
    if (!(el_max > el_min)) el_min -= 0.1, el_max += 0.1;
    auto to_px = [&](double az, double el) {
      return origin + cv::Point(static_cast<int>((az + std::numbers::pi) / (2 * std::numbers::pi) * kPlotW),
                                static_cast<int>((el_max - el) / (el_max - el_min) * kPlotH));
    };
    cv::rectangle(img, origin, origin + cv::Point(kPlotW, kPlotH), kGrey, 1);
    int valid = 0, agree = 0;
    for (std::size_t i = 0; i < panel.views.size(); ++i) {
      const bool f = i < panel.faithful_valid.size() && panel.faithful_valid[i];
      const bool g = i < panel.fast_valid.size() && panel.fast_valid[i];
      valid += f ? 1 : 0;
      agree += f == g ? 1 : 0;
      const cv::Point c = to_px(panel.views[i].azimuth_rad, panel.views[i].elevation_rad);
      cv::circle(img, c, 5, f ? kGreen : kRed, cv::FILLED, cv::LINE_AA);
      cv::circle(img, c, 7, g ? kGreen : kRed, 1, cv::LINE_AA);
    }
    char line[160];
    std::snprintf(line, sizeof line, "%s: %d/%zu valid (fast agrees: %d)", panel.title.c_str(), valid,
                  panel.views.size(), agree);
    text(img, line, origin + cv::Point(-30, -14), 0.42);
    for (int deg = -180; deg <= 180; deg += 90) {
      const cv::Point at = to_px(deg * std::numbers::pi / 180, el_min);
      text(img, std::to_string(deg), at + cv::Point(-12, 16));
    }
    char el[32];
    std::snprintf(el, sizeof el, "%.0f", el_max * 180 / std::numbers::pi);
    text(img, el, origin + cv::Point(-32, 5));
    std::snprintf(el, sizeof el, "%.0f", el_min * 180 / std::numbers::pi);
    text(img, el, origin + cv::Point(-32, kPlotH));
  }
  text(img,
       "azimuth (deg) across, elevation (deg) up, of the rig seen from the object. Fill: faithful (render + track); "
       "ring: fast model. Green valid, red invalid.",
       cv::Point(10, img.rows - 10), 0.42);
  return img;
}

cv::Mat draw_fitness_history(const std::vector<placement::HistoryPoint>& history, int viewpoints) {
  constexpr int kW = 760, kH = 380, kLeft = 60, kTop = 40, kPlotW = 660, kPlotH = 280;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Point origin(kLeft, kTop);
  cv::rectangle(img, origin, origin + cv::Point(kPlotW, kPlotH), kGrey, 1);
  const double n = std::max<double>(1, static_cast<double>(history.size()) - 1);
  double lo = viewpoints, hi = 0;
  for (const auto& h : history) {
    lo = std::min({lo, h.mean_valid, static_cast<double>(h.best.robust)});
    hi = std::max(hi, static_cast<double>(h.best.valid));
  }
  lo = std::floor(std::max(0.0, lo - 2));
  hi = std::ceil(std::min<double>(viewpoints, hi + 2));
  if (!(hi > lo)) hi = lo + 1;
  auto to_px = [&](double i, double v) {
    return origin + cv::Point(static_cast<int>(i / n * kPlotW), static_cast<int>((hi - v) / (hi - lo) * kPlotH));
  };
  std::vector<cv::Point> best, robust, mean;
  // At most one point per pixel column: 3000 loops on 660 pixels.
  const std::size_t step = std::max<std::size_t>(1, history.size() / kPlotW);
  for (std::size_t i = 0; i < history.size(); i += step) {
    best.push_back(to_px(static_cast<double>(i), history[i].best.valid));
    robust.push_back(to_px(static_cast<double>(i), history[i].best.robust));
    mean.push_back(to_px(static_cast<double>(i), history[i].mean_valid));
  }
  if (!history.empty()) {
    best.push_back(to_px(n, history.back().best.valid));
    robust.push_back(to_px(n, history.back().best.robust));
    mean.push_back(to_px(n, history.back().mean_valid));
  }
  cv::polylines(img, best, false, kGreen, 2, cv::LINE_AA);
  cv::polylines(img, mean, false, kBlue, 2, cv::LINE_AA);
  cv::polylines(img, robust, false, kOrange, 2, cv::LINE_AA);
  char s[128];
  std::snprintf(s, sizeof s, "fitness (fast model): valid viewpoints of %d, over %zu loops", viewpoints,
                history.empty() ? std::size_t{0} : history.size() - 1);
  text(img, s, cv::Point(kLeft, 25), 0.55);
  for (int k = 0; k <= 4; ++k) {
    const double v = lo + (hi - lo) * k / 4;
    std::snprintf(s, sizeof s, "%.0f", v);
    text(img, s, to_px(0, v) + cv::Point(-40, 5));
    std::snprintf(s, sizeof s, "%.0f", n * k / 4);
    text(img, s, to_px(n * k / 4, lo) + cv::Point(-10, 18));
  }
  text(img, "loop", cv::Point(kLeft + kPlotW / 2 - 15, kH - 12), 0.5);
  // The legend sits low on the right, under the curves that climb to the top.
  const cv::Point legend(kLeft + kPlotW - 370, kTop + kPlotH - 20);
  const std::pair<cv::Scalar, const char*> entries[] = {
      {kGreen, "best"}, {kOrange, "best: robust"}, {kBlue, "population mean"}};
  for (int k = 0; k < 3; ++k) {
    const cv::Point at = legend + cv::Point(k == 0 ? 0 : (k == 1 ? 80 : 225), 0);
    cv::line(img, at, at + cv::Point(24, 0), entries[k].first, 2);
    text(img, entries[k].second, at + cv::Point(30, 5));
  }
  return img;
}

}  // namespace fabmark::cli
