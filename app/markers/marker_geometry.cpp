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
