// SPDX-License-Identifier: MIT
// The projector's blur where the surface leaves its focal plane. Thin lens: a
// projector pixel focused at distance d_f lights, on a surface at depth d, a disc
// whose diameter is A |d - d_f| / d_f (the cone of light through the aperture A
// converges at d_f); seen from the projector's centre that is, in projector pixels,
//   c(d) = a |d - d_f| / d,   a = A f / d_f   (f: focal length in pixels),
// and a uniform disc of diameter c has the second moment of a Gaussian of sigma c/4
// (a disc of radius R has variance R^2/4 per axis). With the lens's own PSF sigma_0
// the blur is sigma(d) = sqrt(sigma_0^2 + (c/4)^2).
//
// Per frame the projected image is blurred once per level, at a few sigmas spread
// over the range the object's depths need, and each camera pixel blends the two
// levels around its own sigma (a blend of two Gaussians of nearby widths stands in
// for the one between them; with the default lens the levels are a fraction of a
// pixel apart). Only the projector rectangle the object can reach is filtered.
// Buffers are sized at creation; prepare() and sample() do not allocate.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

namespace fabmark::sim {

struct DefocusLens {
  double psf_sigma_px = 0.7;  // sigma_0: the lens at its focal plane, projector pixels
  double aperture_mm = 0;     // A; 0: no depth of field (sigma_0 everywhere)
  double focus_mm = 1000;     // d_f, along the optical axis
  double focal_px = 3200;     // f

  // Circle-of-confusion diameter at depth d, projector pixels.
  [[nodiscard]] double circle_px(double depth_mm) const noexcept;
  [[nodiscard]] double sigma_px(double depth_mm) const noexcept;
};

class ProjectorDefocus {
 public:
  static constexpr int kLevels = 4;
  static constexpr double kMaxSigmaPx = 8;  // bounds the kernels (a surface ~2 d_f away with the default lens)

  ProjectorDefocus() = default;
  ProjectorDefocus(const DefocusLens& lens, int width, int height);

  // Blurs `projected` (CV_32FC3, linear light, projector size) at the levels that
  // cover depths [near_mm, far_mm], inside `reach` (projector pixels; clipped).
  void prepare(const cv::Mat& projected, double near_mm, double far_mm, const cv::Rect& reach);
  // Light at projector point (u, v) for a surface at `depth_mm`.
  [[nodiscard]] Eigen::Vector3f sample(float u, float v, float depth_mm) const noexcept;
  [[nodiscard]] const DefocusLens& lens() const noexcept { return lens_; }
  [[nodiscard]] bool enabled() const noexcept { return lens_.aperture_mm > 0; }

 private:
  [[nodiscard]] Eigen::Vector3f bilinear(const cv::Mat& img, float u, float v) const noexcept;

  DefocusLens lens_;
  std::array<cv::Mat, kLevels> levels_;
  std::array<double, kLevels> sigma_{};
  int used_ = 0;  // levels prepared this frame
  std::vector<float> kernel_;
};

}  // namespace fabmark::sim
