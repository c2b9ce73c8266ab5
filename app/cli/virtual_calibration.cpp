// SPDX-License-Identifier: MIT
#include "app/cli/virtual_calibration.hpp"

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "app/compensation/calibration_files.hpp"
#include "app/compensation/gray_code.hpp"

namespace fabmark::cli {

sim::SurfaceBuffer white_plane(const geometry::PinholeCamera& cam, double depth_mm) {
  sim::SurfaceBuffer s;
  s.resize(cam.width, cam.height);
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto ray = cam.ray(Eigen::Vector2d(x, y));
      if (!ray || ray->z() <= 0) continue;
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(cam.width) + static_cast<std::size_t>(x);
      const double t = depth_mm / ray->z();
      s.triangle[i] = 0;
      s.depth[i] = static_cast<float>(depth_mm);
      s.distance[i] = static_cast<float>(t);
      s.point_model[i] = (*ray * t).cast<float>();
      s.normal_cam[i] = Eigen::Vector3f(0, 0, -1);
      s.cos_incidence[i] = static_cast<float>(ray->z());
      s.albedo_visible[i] = 1.f;
    }
  }
  return s;
}

Result<Calibrated> calibrate(const rig::VirtualWorld& rig, sim::RgbCapture& camera, const std::string& out) {
  const double d = rig.radiometry.reference_distance_mm;
  const auto plane = white_plane(rig.rgb, d);
  cv::Mat capture(rig.rgb.height, rig.rgb.width, CV_8UC3), pattern, frame;
  sim::RgbCaptureStats stats;
  const auto layout = compensation::GrayCodeLayout::for_projector(rig.projector.width, rig.projector.height);
  std::vector<cv::Mat> gray;
  for (int i = 0; i < layout.pattern_count(); ++i) {
    FABMARK_TRY(compensation::render_gray_code_pattern(layout, i, pattern));
    cv::cvtColor(pattern, frame, cv::COLOR_GRAY2RGB);
    FABMARK_TRY(camera.capture(plane, Eigen::Vector3f::Ones(), frame, capture, stats));
    gray.push_back(capture.clone());
  }
  auto map = compensation::decode_gray_code(layout, gray, compensation::GrayCodeDecodeOptions{});
  if (!map) return map.status();
  // The paper rig's white clips the green channel on the white plane at d: calibrate
  // at 200 of 255 (section 3.4's V and E are linear in P, so nothing is lost).
  compensation::ColourMixingOptions mixing_options;
  mixing_options.level = 200;
  std::vector<cv::Mat> five;
  for (int k = 0; k < compensation::kCalibrationColours; ++k) {
    const auto p =
        compensation::calibration_projection(static_cast<compensation::CalibrationColour>(k), mixing_options.level);
    frame = cv::Mat(rig.projector.height, rig.projector.width, CV_8UC3, cv::Scalar(p[0], p[1], p[2]));
    FABMARK_TRY(camera.capture(plane, Eigen::Vector3f::Ones(), frame, capture, stats));
    five.push_back(capture.clone());
  }
  auto mixing = compensation::calibrate_colour_mixing(five, rig.rgb, d, mixing_options);
  if (!mixing) return mixing.status();
  FABMARK_TRY(compensation::write_pixel_map(out + "/pixel_map.bin", *map));
  FABMARK_TRY(compensation::write_colour_mixing(out + "/colour_mixing.bin", *mixing));
  std::fprintf(stderr, "calibration at %.0f mm: %zu camera pixels decoded, %zu projector pixels mapped, %zu with V/E\n",
               d, map->valid_camera_pixels(), map->valid_projector_pixels(), mixing->valid_pixels());
  return Calibrated{std::move(*map), std::move(*mixing)};
}

}  // namespace fabmark::cli
