// SPDX-License-Identifier: MIT
#include "app/markers/marker_geometry.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

namespace fabmark::markers {

const char* to_string(Appearance a) noexcept {
  switch (a) {
    case Appearance::naive: return "naive";
    case Appearance::smoothing: return "smoothing";
    case Appearance::covering: return "covering";
  }
  return "?";
}

bool parse_appearance(const std::string& text, Appearance& out) noexcept {
  if (text == "naive")
    out = Appearance::naive;
  else if (text == "smoothing")
    out = Appearance::smoothing;
  else if (text == "covering")
    out = Appearance::covering;
  else
    return false;
  return true;
}

MarkerTexture::MarkerTexture(double marker_reflectance, double blur_sigma_s)
    : texels_(kResolution, kResolution, CV_32F) {
  const double texel = 2 * kExtent / kResolution;
  constexpr int kSub = 4;  // 4 x 4 samples per texel: area coverage of the sharp edges
  for (int y = 0; y < kResolution; ++y) {
    auto* row = texels_.ptr<float>(y);
    for (int x = 0; x < kResolution; ++x) {
      int dark = 0;
      for (int sy = 0; sy < kSub; ++sy) {
        for (int sx = 0; sx < kSub; ++sx) {
          const double a = -kExtent + (x + (sx + 0.5) / kSub) * texel;
          const double b = -kExtent + (y + (sy + 0.5) / kSub) * texel;
          dark += marker_dark(a, b) ? 1 : 0;
        }
      }
      const double f = static_cast<double>(dark) / (kSub * kSub);
      row[x] = static_cast<float>(1.0 - f * (1.0 - marker_reflectance));
    }
  }
  if (blur_sigma_s > 0) {
    // Blur the darkness (1 - reflectance), which is 0 outside the marker, so the
    // zero padding of BORDER_CONSTANT is the background itself.
    const double sigma_px = blur_sigma_s / texel;
    cv::Mat darkness = 1.0 - texels_;
    cv::GaussianBlur(darkness, darkness, cv::Size(0, 0), sigma_px, sigma_px, cv::BORDER_CONSTANT);
    texels_ = 1.0 - darkness;
  }
  // A cell is flat when its four texels are all paper or all ink (within the
  // tolerance of those two values): every bilinear sample in a run of flat cells
  // of one kind is within 2 kFlatTolerance of any other. A run of paper cannot
  // meet a run of ink without a mixed cell between them, so the distance to the
  // nearest mixed cell bounds the run. The border counts as mixed (sample() is 1
  // beyond it without a texel).
  const auto ink = static_cast<float>(marker_reflectance);
  const auto kind = [&](float v) {
    return std::abs(v - 1.f) <= kFlatTolerance ? 1 : std::abs(v - ink) <= kFlatTolerance ? 2 : 0;
  };
  constexpr int kCells = kResolution - 1;
  cv::Mat flat(kCells + 2, kCells + 2, CV_8U, cv::Scalar(0));
  for (int y = 0; y < kCells; ++y) {
    const float* r0 = texels_.ptr<float>(y);
    const float* r1 = texels_.ptr<float>(y + 1);
    auto* f = flat.ptr<std::uint8_t>(y + 1) + 1;
    for (int x = 0; x < kCells; ++x) {
      const int k = kind(r0[x]);
      f[x] = k != 0 && kind(r0[x + 1]) == k && kind(r1[x]) == k && kind(r1[x + 1]) == k ? 255 : 0;
    }
  }
  cv::Mat distance;
  cv::distanceTransform(flat, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  flat_cells_ = distance(cv::Rect(1, 1, kCells, kCells)).clone();
}

float MarkerTexture::flat_reach(double a, double b) const noexcept {
  const double scale = kResolution / (2 * kExtent);
  const double fx = (a + kExtent) * scale - 0.5, fy = (b + kExtent) * scale - 0.5;
  if (!(fx >= 0 && fy >= 0 && fx < kResolution - 1 && fy < kResolution - 1)) return 0.f;
  const float cells = flat_cells_.at<float>(static_cast<int>(fy), static_cast<int>(fx));
  // A point within R of (a, b) lies in a cell whose centre is within R + sqrt(2)
  // cells of this cell's centre (each point is within sqrt(2)/2 of its own).
  return std::max(0.f, cells - 1.5f) / static_cast<float>(scale);
}

float MarkerTexture::sample(double a, double b) const noexcept {
  const double scale = kResolution / (2 * kExtent);
  const double fx = (a + kExtent) * scale - 0.5, fy = (b + kExtent) * scale - 0.5;
  if (fx < 0 || fy < 0 || fx >= kResolution - 1 || fy >= kResolution - 1) return 1.0f;
  const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
  const auto wx = static_cast<float>(fx - x0), wy = static_cast<float>(fy - y0);
  const float* r0 = texels_.ptr<float>(y0);
  const float* r1 = texels_.ptr<float>(y0 + 1);
  return (r0[x0] * (1 - wx) + r0[x0 + 1] * wx) * (1 - wy) + (r1[x0] * (1 - wx) + r1[x0 + 1] * wx) * wy;
}

}  // namespace fabmark::markers
