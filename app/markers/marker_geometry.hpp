// SPDX-License-Identifier: MIT
// The fabmark marker (paper section 3.2.1, Fig. 3): a checker corner inside a ring,
// no identity. Drawn in the marker's tangent plane, in units of the marker size s
// (the ring's outer diameter), with coordinates (a, b) along the marker's tangent
// and bitangent (bitangent = normal x tangent):
//
//   dark ring        kRingInner <= r <= kRingOuter            (r = sqrt(a^2 + b^2))
//   light gap        kCheckerRadius < r < kRingInner
//   checker disk     r <= kCheckerRadius: dark where a * b > 0 (quadrants I and III),
//                    light where a * b < 0, so the corner sits exactly at the centre
//   outside          r > kRingOuter: background
//
// The ring gives two nested closed contours after binarisation (outer and inner
// boundary); the checker corner is the sub-pixel-accurate centre.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace fabmark::markers {

constexpr double kRingOuter = 0.5;       // of s: the ring's outer radius (diameter = s)
constexpr double kRingInner = 0.38;      // of s
constexpr double kCheckerRadius = 0.28;  // of s

// Reflectances of the paper's naive marker (section 4.1): RGB (77,77,77) markers on
// (255,255,255) background, as a fraction of the background.
constexpr double kNaiveMarkerReflectance = 77.0 / 255.0;

// 1 where the marker is dark, 0 where light or outside; (a, b) in units of s.
inline bool marker_dark(double a, double b) noexcept {
  const double r2 = a * a + b * b;
  if (r2 > kRingOuter * kRingOuter) return false;
  if (r2 >= kRingInner * kRingInner) return true;
  if (r2 > kCheckerRadius * kCheckerRadius) return false;
  return a * b > 0;
}

enum class Appearance { naive, smoothing, covering };

const char* to_string(Appearance a) noexcept;
bool parse_appearance(const std::string& text, Appearance& out) noexcept;

// A baked marker texture: reflectance relative to the background (1 = background)
// over [-kExtent, kExtent]^2 in units of s, sampled bilinearly. Naive is the sharp
// marker (area-averaged per texel); smoothing is the naive texture low-passed by a
// Gaussian of `sigma` (units of s: the paper's filter window); covering's optical
// effect (scattering in the thin layer) is applied by the virtual rig, not here.
class MarkerTexture {
 public:
  static constexpr double kExtent = 0.8;  // beyond the ring, so blurred edges fit
  static constexpr int kResolution = 640;

  MarkerTexture(double marker_reflectance, double blur_sigma_s);

  // Reflectance at (a, b) in units of s; 1 outside the texture.
  [[nodiscard]] float sample(double a, double b) const noexcept;
  [[nodiscard]] const cv::Mat& texels() const noexcept { return texels_; }
  // How far around (a, b), in units of s, sample() stays within 2 kFlatTolerance of
  // sample(a, b): inside the paper and inside the ink, away from every edge. 0 on or
  // near an edge, and outside the texture. A renderer that integrates a pixel's
  // footprint over the texture needs a single sample where the footprint fits.
  [[nodiscard]] float flat_reach(double a, double b) const noexcept;
  // 1/2048 of the paper's reflectance: an eighth of an 8-bit step.
  static constexpr float kFlatTolerance = 1.f / 2048;

 private:
  cv::Mat texels_;  // CV_32F, kResolution^2
  // Per bilinear cell (texels [x, x+1] x [y, y+1]), the distance in cells to the
  // nearest cell whose four texels are not all paper or all ink (or to the border).
  cv::Mat flat_cells_;  // CV_32F, (kResolution - 1)^2
};

}  // namespace fabmark::markers
