// SPDX-License-Identifier: MIT
#include "app/sim/projector_defocus.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fabmark::sim {

double DefocusLens::circle_px(double depth_mm) const noexcept {
  if (!(aperture_mm > 0) || !(depth_mm > 0) || !(focus_mm > 0)) return 0;
  return aperture_mm * focal_px / focus_mm * std::abs(depth_mm - focus_mm) / depth_mm;
}

double DefocusLens::sigma_px(double depth_mm) const noexcept {
  const double c = circle_px(depth_mm) / 4;
  return std::min(std::sqrt(psf_sigma_px * psf_sigma_px + c * c), ProjectorDefocus::kMaxSigmaPx);
}

ProjectorDefocus::ProjectorDefocus(const DefocusLens& lens, int width, int height) : lens_(lens) {
  if (!enabled()) return;
  for (auto& l : levels_) l = cv::Mat(height, width, CV_32FC3, cv::Scalar::all(0));
  kernel_.assign(2 * static_cast<std::size_t>(std::ceil(3 * kMaxSigmaPx)) + 1, 0.f);
}

void ProjectorDefocus::prepare(const cv::Mat& projected, double near_mm, double far_mm, const cv::Rect& reach) {
  used_ = 0;
  if (!enabled() || projected.size() != levels_[0].size()) return;
  // sigma(d) grows with |d - d_f| / d, so over [near, far] it is smallest at the
  // focal plane if that lies inside, else at the nearer end of the range to it.
  const double lo = (near_mm <= lens_.focus_mm && lens_.focus_mm <= far_mm)
                        ? lens_.sigma_px(lens_.focus_mm)
                        : std::min(lens_.sigma_px(near_mm), lens_.sigma_px(far_mm));
  const double hi = std::max(lens_.sigma_px(near_mm), lens_.sigma_px(far_mm));
  // Levels a twentieth of a pixel apart or closer add nothing: use fewer.
  used_ = hi - lo < 0.05 ? 1 : kLevels;
  const int radius_max = static_cast<int>(std::ceil(3 * hi)) + 1;
  const cv::Rect full(0, 0, projected.cols, projected.rows);
  const cv::Rect inner = reach & full;
  if (inner.area() <= 0) {
    used_ = 0;
    return;
  }
  // Filter a margin beyond the reach so its border pixels see their true neighbours.
  const cv::Rect outer = cv::Rect(inner.x - radius_max, inner.y - radius_max, inner.width + 2 * radius_max,
                                  inner.height + 2 * radius_max) &
                         full;
  for (int l = 0; l < used_; ++l) {
    const double s = used_ == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * l / (used_ - 1);
    sigma_[static_cast<std::size_t>(l)] = s;
    const int r = std::max(1, static_cast<int>(std::ceil(3 * s)));
    double sum = 0;
    for (int i = -r; i <= r; ++i) {
      const double v = std::exp(-0.5 * i * i / (s * s));
      kernel_[static_cast<std::size_t>(i + r)] = static_cast<float>(v);
      sum += v;
    }
    for (int i = 0; i < 2 * r + 1; ++i) kernel_[static_cast<std::size_t>(i)] /= static_cast<float>(sum);
    const cv::Mat k(2 * r + 1, 1, CV_32F, kernel_.data());
    cv::Mat dst = levels_[static_cast<std::size_t>(l)](outer);
    cv::sepFilter2D(projected(outer), dst, CV_32F, k, k, cv::Point(-1, -1), 0,
                    cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
  }
}

Eigen::Vector3f ProjectorDefocus::bilinear(const cv::Mat& img, float u, float v) const noexcept {
  const float fu = std::clamp(u, 0.f, static_cast<float>(img.cols - 1));
  const float fv = std::clamp(v, 0.f, static_cast<float>(img.rows - 1));
  const int x0 = std::min(static_cast<int>(fu), img.cols - 2), y0 = std::min(static_cast<int>(fv), img.rows - 2);
  const float wx = fu - static_cast<float>(x0), wy = fv - static_cast<float>(y0);
  const auto* r0 = img.ptr<float>(y0) + 3 * x0;
  const auto* r1 = img.ptr<float>(y0 + 1) + 3 * x0;
  Eigen::Vector3f out;
  for (int c = 0; c < 3; ++c) {
    out[c] = (r0[c] * (1 - wx) + r0[3 + c] * wx) * (1 - wy) + (r1[c] * (1 - wx) + r1[3 + c] * wx) * wy;
  }
  return out;
}

Eigen::Vector3f ProjectorDefocus::sample(float u, float v, float depth_mm) const noexcept {
  if (used_ == 0) return Eigen::Vector3f::Zero();
  if (used_ == 1) return bilinear(levels_[0], u, v);
  const double s = lens_.sigma_px(depth_mm);
  const double step = (sigma_[static_cast<std::size_t>(used_ - 1)] - sigma_[0]) / (used_ - 1);
  const double t = std::clamp((s - sigma_[0]) / step, 0.0, static_cast<double>(used_ - 1));
  const int l0 = std::min(static_cast<int>(t), used_ - 2);
  const auto w = static_cast<float>(t - l0);
  return bilinear(levels_[static_cast<std::size_t>(l0)], u, v) * (1 - w) +
         bilinear(levels_[static_cast<std::size_t>(l0 + 1)], u, v) * w;
}

}  // namespace fabmark::sim
