// SPDX-License-Identifier: MIT
#include "app/sim/motion_blur.hpp"

#include <array>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fabmark::sim {
namespace {

// Samples along the motion: one per pixel of travel keeps the average a box of the
// motion's length (as the sensor integrates it); the cap bounds the cost for a
// motion far beyond anything the trackers follow (64 px is 16 m/s over the IR
// strobe's 2 ms, and 0.5 m/s over the RGB camera's 16.7 ms at its 3600 px focal
// length).
constexpr int kMaxSamples = 64;

// Bilinear read of channel `ch` of a `Channels`-channel float image.
template <int Channels>
inline float bilinear(const cv::Mat& img, float x, float y, int ch) noexcept {
  x = std::clamp(x, 0.f, static_cast<float>(img.cols - 1));
  y = std::clamp(y, 0.f, static_cast<float>(img.rows - 1));
  const int x0 = std::min(static_cast<int>(x), img.cols - 2 < 0 ? 0 : img.cols - 2);
  const int y0 = std::min(static_cast<int>(y), img.rows - 2 < 0 ? 0 : img.rows - 2);
  const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
  const float wx = x - static_cast<float>(x0), wy = y - static_cast<float>(y0);
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y1);
  const auto at = [ch](const float* r, int xx) { return r[Channels * xx + ch]; };
  return (at(r0, x0) * (1 - wx) + at(r0, x1) * wx) * (1 - wy) + (at(r1, x0) * (1 - wx) + at(r1, x1) * wx) * wy;
}

}  // namespace

void MotionBlur::measure(const render::SurfaceBuffer& view, const geometry::PinholeCamera& camera,
                         const geometry::RigidTransform& start, const geometry::RigidTransform& end) {
  measure(view, camera, {}, std::span(&start, 1), std::span(&end, 1));
}

void MotionBlur::measure(const render::SurfaceBuffer& view, const geometry::PinholeCamera& camera,
                         std::span<const std::uint8_t> owner, std::span<const geometry::RigidTransform> starts,
                         std::span<const geometry::RigidTransform> ends) {
  const auto n = static_cast<std::size_t>(view.width) * static_cast<std::size_t>(view.height);
  if (mx_.size() != n) {
    mx_.assign(n, 0.f);
    my_.assign(n, 0.f);
  }
  width_ = view.width;
  roi_x0_ = view.roi_x0;
  roi_y0_ = view.roi_y0;
  roi_x1_ = view.roi_x1;
  roi_y1_ = view.roi_y1;
  const auto fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  double sx = 0, sy = 0;
  long count = 0;
  float longest2 = 0;
  // Each object's poses in float once (a few objects at most: more are left sharp).
  constexpr std::size_t kMaxObjects = 8;
  const std::size_t objects = std::min({starts.size(), ends.size(), kMaxObjects});
  std::array<Eigen::Matrix3f, kMaxObjects> r0, r1;
  std::array<Eigen::Vector3f, kMaxObjects> t0, t1;
  for (std::size_t k = 0; k < objects; ++k) {
    r0[k] = starts[k].R.cast<float>(), r1[k] = ends[k].R.cast<float>();
    t0[k] = starts[k].t.cast<float>(), t1[k] = ends[k].t.cast<float>();
  }
  for (int y = view.roi_y0; y < view.roi_y1; ++y) {
    for (int x = view.roi_x0; x < view.roi_x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(view.width) + x;
      const std::size_t k = i < owner.size() ? owner[i] : 0;
      if (!view.covered(i) || k >= objects) {
        mx_[i] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      const Eigen::Vector3f& p = view.point_model[i];
      const Eigen::Vector3f a = r0[k] * p + t0[k], b = r1[k] * p + t1[k];
      if (!(a.z() > 0 && b.z() > 0)) {
        mx_[i] = my_[i] = 0.f;
        continue;
      }
      const float dx = fx * (b.x() / b.z() - a.x() / a.z());
      const float dy = fy * (b.y() / b.z() - a.y() / a.z());
      mx_[i] = dx;
      my_[i] = dy;
      sx += dx;
      sy += dy;
      ++count;
      longest2 = std::max(longest2, dx * dx + dy * dy);
    }
  }
  mean_x_ = count > 0 ? static_cast<float>(sx / static_cast<double>(count)) : 0.f;
  mean_y_ = count > 0 ? static_cast<float>(sy / static_cast<double>(count)) : 0.f;
  extent_ = std::sqrt(longest2);
}

cv::Rect MotionBlur::reach(const cv::Rect& region, int width, int height) const noexcept {
  const int r = reach_px();
  return cv::Rect(region.x - r, region.y - r, region.width + 2 * r, region.height + 2 * r) &
         cv::Rect(0, 0, width, height);
}

void MotionBlur::apply(cv::Mat& irradiance, const cv::Rect& region) {
  if (irradiance.type() == CV_32FC3)
    apply_channels<3>(irradiance, region);
  else
    apply_channels<1>(irradiance, region);
}

template <int Channels>
void MotionBlur::apply_channels(cv::Mat& irradiance, const cv::Rect& region) {
  if (extent_ < 0.05f || region.area() <= 0) return;  // a twentieth of a pixel: nothing to see
  // The region changes size with the object: copy into a view of a buffer sized once
  // for the whole image, so no frame allocates.
  if (sharp_.rows < irradiance.rows || sharp_.cols < irradiance.cols || sharp_.type() != irradiance.type())
    sharp_.create(irradiance.size(), irradiance.type());
  cv::Mat sharp = sharp_(cv::Rect(0, 0, region.width, region.height));
  irradiance(region).copyTo(sharp);
  for (int y = region.y; y < region.y + region.height; ++y) {
    auto* out = irradiance.ptr<float>(y);
    for (int x = region.x; x < region.x + region.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + x;
      float dx = mean_x_, dy = mean_y_;
      const bool measured = x >= roi_x0_ && x < roi_x1_ && y >= roi_y0_ && y < roi_y1_;
      if (measured && !std::isnan(mx_[i])) {
        dx = mx_[i];
        dy = my_[i];
      }
      const float length = std::sqrt(dx * dx + dy * dy);
      if (length < 0.05f) continue;
      const int samples = std::clamp(static_cast<int>(std::ceil(length)) + 1, 2, kMaxSamples);
      float sum[Channels] = {};
      for (int k = 0; k < samples; ++k) {
        // Midpoints of equal sub-intervals of the exposure (s in [-1/2, 1/2]).
        const float s = (static_cast<float>(k) + 0.5f) / static_cast<float>(samples) - 0.5f;
        const float sx = static_cast<float>(x - region.x) - s * dx, sy = static_cast<float>(y - region.y) - s * dy;
        for (int ch = 0; ch < Channels; ++ch) sum[ch] += bilinear<Channels>(sharp, sx, sy, ch);
      }
      for (int ch = 0; ch < Channels; ++ch) out[Channels * x + ch] = sum[ch] / static_cast<float>(samples);
    }
  }
}

}  // namespace fabmark::sim
