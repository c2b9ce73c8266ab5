// SPDX-License-Identifier: MIT
// The correspondence between RGB-camera pixels and projector pixels that Gray code
// measures. Forward: for each camera pixel, the projector pixel lighting the surface
// it sees (or none). Inverse: for each projector pixel, the camera pixel that sees
// where it lands: the compensator computes each projector pixel from that camera
// pixel's capture, target and distance (paper section 3.4: per-pixel, independent).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "platform/status.hpp"

namespace fabmark::compensation {

struct PixelMap {
  int camera_width = 0;
  int camera_height = 0;
  int projector_width = 0;
  int projector_height = 0;
  // Row-major; -1 where there is no correspondence.
  std::vector<std::int32_t> projector_of_camera;  // index y_p * projector_width + x_p
  std::vector<std::int32_t> camera_of_projector;  // index y_c * camera_width + x_c

  [[nodiscard]] std::size_t valid_camera_pixels() const noexcept;
  [[nodiscard]] std::size_t valid_projector_pixels() const noexcept;
  [[nodiscard]] Status validate() const;
};

// Builds camera_of_projector from projector_of_camera: each projector pixel takes
// the camera pixel nearest to the centroid of the camera pixels that decoded to it;
// projector pixels no camera pixel decoded to (the camera samples the surface more
// coarsely there) take the camera pixel of a decoded neighbour within `fill_radius`.
void build_inverse(PixelMap& map, int fill_radius = 2);

// A camera-view image (CV_8UC3, camera-sized) as the projector frame that puts each
// projector pixel's camera pixel there (camera_of_projector): what a projector
// without the compensation loop shows for a target. Black where the map has no
// camera pixel; an image of another size or type is refused.
Result<cv::Mat> camera_to_projector(const cv::Mat& camera_rgb, const PixelMap& map);

}  // namespace fabmark::compensation
