// SPDX-License-Identifier: MIT
#include "app/cli/world_report.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace fabmark::cli {
namespace {

const char* on(bool b) { return b ? "true" : "false"; }

}  // namespace

std::string world_json(const rig::VirtualWorld& w, const sim::Trajectory& tr, bool ir_motion_blurred,
                       double rgb_exposure_ms) {
  const double peak = 2 * std::numbers::pi / tr.period_s *
                      std::hypot(tr.amplitude_mm.x(), 2 * tr.amplitude_mm.y(), tr.amplitude_mm.z());
  const rig::Radiometry& r = w.radiometry;
  const double focus = r.projector_focus_mm > 0 ? r.projector_focus_mm : r.reference_distance_mm;
  const bool noise = w.rgb_sensor.read_noise > 0 || w.rgb_sensor.shot_noise > 0 || w.ir_sensor.read_noise > 0 ||
                     w.ir_sensor.shot_noise > 0;
  char json[2048];
  const int n = std::snprintf(
      json, sizeof json,
      "{\"motion\": {\"peak_speed_mm_s\": %.1f, \"spin_deg_s\": %.1f, \"period_s\": %.3f}, "
      "\"projector_gamma\": %.3f, \"projector_black\": %.4f, \"projector_psf_sigma_px\": %.2f, "
      "\"rgb_sensor\": {\"read_noise\": %.2f, \"shot_noise\": %.3f, \"blur_sigma_px\": %.2f}, "
      "\"ir_sensor\": {\"read_noise\": %.2f, \"shot_noise\": %.3f, \"blur_sigma_px\": %.2f}, "
      "\"effects\": {"
      "\"projector_response\": {\"on\": %s, \"gamma\": %.3f, \"black\": %.4f}, "
      "\"vignetting\": {\"on\": %s, \"projector\": %.2f, \"rgb\": %.2f, \"ir\": %.2f}, "
      "\"projector_defocus\": {\"on\": %s, \"aperture_mm\": %.1f, \"focus_mm\": %.0f, \"psf_sigma_px\": %.2f}, "
      "\"gloss\": {\"on\": %s, \"fresnel_f0\": %.3f, \"exponent\": %.1f}, "
      "\"ambient\": {\"on\": %s, \"E\": [%.4f, %.4f, %.4f], \"sky_fraction\": %.2f, \"ir_ambient\": %.3f}, "
      "\"camera_noise\": {\"on\": %s, \"rgb_read\": %.2f, \"rgb_shot\": %.3f, \"ir_read\": %.2f, \"ir_shot\": %.3f}, "
      "\"ir_motion_blur\": {\"on\": %s, \"exposure_ms\": %.2f}, "
      "\"rgb_motion_blur\": {\"on\": %s, \"exposure_ms\": %.2f}, "
      "\"print\": {\"on\": %s, \"dot_gain\": %.3f, \"ink_density_rgb\": [%.3f, %.3f, %.3f], \"edge_blur_s\": %.3f}}, "
      "\"real_time\": true}",
      peak, tr.spin_rad_per_s * 180 / std::numbers::pi, tr.period_s, r.projector_gamma, r.projector_black,
      r.projector_psf_sigma_px, w.rgb_sensor.read_noise, w.rgb_sensor.shot_noise, w.rgb_sensor.blur_sigma_px,
      w.ir_sensor.read_noise, w.ir_sensor.shot_noise, w.ir_sensor.blur_sigma_px,
      on(r.projector_gamma != 1 || r.projector_black > 0), r.projector_gamma, r.projector_black,
      on(w.vignetting.projector > 0 || w.vignetting.rgb > 0 || w.vignetting.ir > 0), w.vignetting.projector,
      w.vignetting.rgb, w.vignetting.ir, on(r.projector_aperture_mm > 0), r.projector_aperture_mm, focus,
      r.projector_psf_sigma_px, on(w.gloss.fresnel_f0 > 0), w.gloss.fresnel_f0, w.gloss.exponent,
      on(r.E.maxCoeff() > 0 || w.ir_ambient > 0), r.E.x(), r.E.y(), r.E.z(), r.ambient_sky_fraction, w.ir_ambient,
      on(noise), w.rgb_sensor.read_noise, w.rgb_sensor.shot_noise, w.ir_sensor.read_noise, w.ir_sensor.shot_noise,
      on(ir_motion_blurred && w.ir_exposure_ms > 0), w.ir_exposure_ms, on(ir_motion_blurred && rgb_exposure_ms > 0),
      rgb_exposure_ms, on(!w.print.identity()), w.print.dot_gain, w.print.ink_density_rgb.x(),
      w.print.ink_density_rgb.y(), w.print.ink_density_rgb.z(), w.print.edge_blur_s);
  return n > 0 && n < static_cast<int>(sizeof json) ? std::string(json) : std::string("{}");
}

}  // namespace fabmark::cli
