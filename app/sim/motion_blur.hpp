// SPDX-License-Identifier: MIT
// Motion blur: a camera integrates the light over its exposure while the object
// moves (the IR cameras over the strobe's pulse, the RGB camera over its exposure). The exposure is rendered once, at
// its middle pose, and each pixel then averages that image along its own image-space motion over the exposure:
//   I(x) = integral over s in [-1/2, 1/2] of I_mid(x - s m(x)) ds,
// m(x) = the image displacement, start to end of the exposure, of the surface point
// the pixel sees at mid-exposure (pinhole projection; the lens distortion changes
// the few-pixel motion by under 5 % at the corners of the default IR camera and is
// left out). Pixels that see no object take the object's mean motion, so its
// silhouette smears outward too. Exact for a translation parallel to the image
// plane; for rotation and depth motion it is first order in the motion, which is a
// few pixels over a 2 ms strobe. Buffers are sized once; apply() does not allocate.
#pragma once

#include <cstdint>
#include <span>

#include <opencv2/core.hpp>
#include <vector>

#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "app/render/surface_buffer.hpp"

namespace fabmark::sim {

class MotionBlur {
 public:
  // The motion of what `view` shows, from `start` to `end` (model -> this camera).
  void measure(const render::SurfaceBuffer& view, const geometry::PinholeCamera& camera,
               const geometry::RigidTransform& start, const geometry::RigidTransform& end);
  // Several objects in one view: pixel i shows object owner[i], which moves from
  // starts[owner[i]] to ends[owner[i]] (model -> this camera).
  void measure(const render::SurfaceBuffer& view, const geometry::PinholeCamera& camera,
               std::span<const std::uint8_t> owner, std::span<const geometry::RigidTransform> starts,
               std::span<const geometry::RigidTransform> ends);
  // Longest image-space motion over the exposure, pixels (0 when still).
  [[nodiscard]] float extent_px() const noexcept { return extent_; }
  // How far the blur reaches outside the object's region: half the longest motion.
  [[nodiscard]] int reach_px() const noexcept { return static_cast<int>(std::ceil(0.5f * extent_)) + 1; }
  // Blurs `irradiance` (CV_32F or CV_32FC3) inside `region` along the measured motion.
  void apply(cv::Mat& irradiance, const cv::Rect& region);
  // `region` grown by the blur's reach and kept inside a width x height image.
  [[nodiscard]] cv::Rect reach(const cv::Rect& region, int width, int height) const noexcept;

 private:
  int width_ = 0;
  int roi_x0_ = 0, roi_y0_ = 0, roi_x1_ = 0, roi_y1_ = 0;  // where mx_, my_ were measured
  std::vector<float> mx_, my_;                             // per pixel motion, start to end, pixels; NaN: no object
  float mean_x_ = 0, mean_y_ = 0, extent_ = 0;
  cv::Mat sharp_;  // the mid-exposure image of the region (image-sized, once)

  template <int Channels>
  void apply_channels(cv::Mat& irradiance, const cv::Rect& region);
};

}  // namespace fabmark::sim
