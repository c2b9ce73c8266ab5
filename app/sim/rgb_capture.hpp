// SPDX-License-Identifier: MIT
// The virtual rig's RGB camera looking at the projection (paper eq. (1)):
//   C = v_c (A ((d / d(t))^2 cos(theta) V P + E(n)) + (d / d(t))^2 S(n) V P)
// per camera pixel, with P the projector pixel lighting the surface point the pixel
// sees. Projector and camera share the optical centre and axes (coaxial), so a
// camera pixel's ray always lands on the same projector point whatever the depth:
// that map is computed once. P is the projector frame through its response (gamma,
// black level), blurred by its PSF and its defocus at the pixel's depth
// (projector_defocus.hpp), times the projector lens's vignetting; (d / d(t))^2 is the
// inverse-square fall-off relative to the calibration distance d (eq. (5));
// cos(theta) the Lambertian foreshortening, which the paper leaves to A; A the
// visible reflectance (albedo through the printer's ink colour, times the object's
// base colour); E(n) the room light, partly from the ceiling; S the printed
// surface's glossy lobe, lit by the coaxial projector so its half-vector is the
// viewing ray; v_c the camera lens's vignetting (rig::VirtualWorld for each).
// Then the sensor: optical blur, clipping at full scale (counted), shot and read
// noise, quantisation to 8 bits. Deterministic for a seed; no allocation per frame.
// An occluder in the surface buffer (occluder.hpp) is lit the same way, with its
// own colour in place of the print's.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "app/render/surface_buffer.hpp"
#include "app/rig/virtual_world.hpp"
#include "app/sim/ir_imager.hpp"
#include "app/sim/motion_blur.hpp"
#include "app/sim/occluder.hpp"
#include "app/sim/projector_defocus.hpp"
#include "app/sim/specular_table.hpp"
#include "platform/status.hpp"

namespace fabmark::sim {

struct RgbCaptureStats {
  int surface_pixels = 0;  // camera pixels that see the object
  int clipped_pixels = 0;  // ... with some channel above full scale before noise
};

class RgbCapture {
 public:
  static Result<RgbCapture> create(const rig::VirtualWorld& rig, std::uint64_t seed);

  // `projector_rgb`: CV_8UC3, RGB, projector size, linear in light. `out_rgb`:
  // CV_8UC3, RGB, camera size, allocated by the caller. Pixels that see no object
  // see a black background (the environment light falls on nothing in view).
  Status capture(const render::SurfaceBuffer& surface, const Eigen::Vector3f& base_colour, const cv::Mat& projector_rgb,
                 cv::Mat& out_rgb, RgbCaptureStats& stats);
  // An exposure across a flip: `first` on screen for `first_share` of it, then
  // `second` (same format); their light adds after the projector's response.
  // `motion` (measured on `surface`, the exposure's middle): the object moved
  // during the exposure, and the image carries that blur (null: it stood still).
  Status capture(const render::SurfaceBuffer& surface, const Eigen::Vector3f& base_colour, const cv::Mat& first,
                 const cv::Mat& second, float first_share, cv::Mat& out_rgb, RgbCaptureStats& stats,
                 MotionBlur* motion = nullptr);

  // Noise off: the expected capture, for tests that need exact values.
  void set_noise(bool on) noexcept { noise_ = on; }
  // What is in view is not the printed object (the calibration's paper board and
  // white card): matte, and not printed with the object's ink.
  void set_matte_unprinted() noexcept {
    specular_ = SpecularTable{};
    ink_ = Eigen::Vector3f::Ones();
  }
  [[nodiscard]] const rig::Radiometry& radiometry() const noexcept { return radiometry_; }
  // The colour of what the surface buffer marks as the occluder (render::kOccluderTriangle).
  void set_occluder_colour(const Eigen::Vector3f& rgb) noexcept { occluder_colour_ = rgb; }

 private:
  RgbCapture() = default;
  void blur(std::vector<float>& image, int width, int height, const std::vector<float>& kernel) noexcept;

  rig::Radiometry radiometry_;
  rig::SensorModel sensor_;
  int camera_width_ = 0, camera_height_ = 0;
  int projector_width_ = 0, projector_height_ = 0;
  std::vector<float> map_x_, map_y_;  // projector coordinates of each camera pixel's ray; < -1 = none
  std::vector<float> camera_vignette_, projector_vignette_;  // per camera pixel (coaxial: one ray, one angle)
  ProjectorDefocus defocus_;
  SpecularTable specular_;
  Eigen::Vector3f ink_ = Eigen::Vector3f::Ones();  // the printer's ink density per channel
  Eigen::Vector3f occluder_colour_ = Occluder{}.albedo_rgb;
  Eigen::Vector3f up_ = -Eigen::Vector3f::UnitY();  // the room's up, in the camera frame
  float sky_fraction_ = 0, sky_norm_ = 2;           // E(n) (rig::Radiometry::ambient_sky_fraction)
  std::vector<float> response_;                     // projector light per byte, [0, 1]
  std::vector<float> projector_kernel_, camera_kernel_;
  std::vector<float> projected_;   // projector frame in [0, 1], 3 floats a pixel
  std::vector<float> irradiance_;  // camera image before the sensor, 3 floats a pixel
  std::vector<float> scratch_;
  NoiseSource noise_table_;  // table-driven normal samples (ir_imager.hpp): cheap per pixel
  std::uint64_t noise_state_ = 0;
  bool noise_ = true;
};

}  // namespace fabmark::sim
