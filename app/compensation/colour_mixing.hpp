// SPDX-License-Identifier: MIT
// Per-pixel colour-mixing matrix V and environment light E (paper eq. (1):
// C = A (V P + E)), calibrated offline from five uniform projections (white, black,
// red, green, blue) on a white surface at distance d (paper section 3.4). They hold
// at the calibration surface's distance from the projector, so each pixel keeps that
// distance too: eq. (5) scales the projection by (d(t) / d)^2 with d per pixel.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "app/geometry/camera_model.hpp"
#include "platform/status.hpp"

namespace fabmark::compensation {

struct ColourMixing {
  int width = 0;  // RGB camera pixels
  int height = 0;
  double plane_distance_mm = 0;  // the white plane's depth, the paper's d
  // Per camera pixel, row-major; C and E in [0, 1] of the camera's full scale, P in
  // [0, 1] of the projector's.
  std::vector<Eigen::Matrix3f> V;
  std::vector<Eigen::Vector3f> E;
  std::vector<float> distance_mm;  // from the optical centre to the plane along the pixel's ray
  std::vector<std::uint8_t> valid;

  [[nodiscard]] std::size_t valid_pixels() const noexcept;
  [[nodiscard]] Status validate() const;
};

// The five uniform projections, in this order.
enum class CalibrationColour { white, black, red, green, blue };
constexpr int kCalibrationColours = 5;
// The projector RGB (0-255) of each calibration projection; `level` is the value of
// the lit channels: below 255 when full white would clip the camera on the white
// plane (V and E are linear, so any level recovers them).
std::array<std::uint8_t, 3> calibration_projection(CalibrationColour c, std::uint8_t level = 255) noexcept;

struct ColourMixingOptions {
  std::uint8_t level = 255;       // the lit channels' value in the five projections
  int saturation_level = 254;     // a channel at or above this clipped: the pixel is not calibrated
  double min_determinant = 1e-4;  // |det V| below this: V^-1 would amplify noise without bound
};

// `captures` are the RGB camera's CV_8UC3 images (RGB order) of the five
// projections on a white plane at depth `plane_distance_mm`, seen by `camera`.
// V and E are the per-pixel least-squares fit of C = V P + E to the five (A = 1 on
// the white surface): five equations, four unknowns per channel, so the white
// projection averages the noise of the other four rather than being wasted.
Result<ColourMixing> calibrate_colour_mixing(std::span<const cv::Mat> captures, const geometry::PinholeCamera& camera,
                                             double plane_distance_mm, const ColourMixingOptions& options);

}  // namespace fabmark::compensation
