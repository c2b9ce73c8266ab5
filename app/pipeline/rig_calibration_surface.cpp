// SPDX-License-Identifier: MIT
// Step 3 of the calibration on the rig: the white surface's distance by IR
// stereo, then the coaxial pixel map and V, E on it (rig_calibration.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/calibration/chessboard_detector.hpp"
#include "app/calibration/projector_calibration.hpp"
#include "app/geometry/stereo.hpp"
#include "app/image/image_io.hpp"
#include "app/pipeline/rig_calibration.hpp"
#include "app/pipeline/rig_calibration_common.hpp"
#include "app/rig/rig_file.hpp"

namespace fabmark::pipeline {
namespace {

double median(std::vector<float> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

Result<SurfaceResult> calibrate_surface_on_rig(const hal::Rig& rig, CalibrationOperator& person,
                                               const RigCalibrationOptions& options, const CamerasResult& cameras) {
  SurfaceResult result;
  person.cue(CalibrationCue::board_on_surface, 0,
             "put the white surface where the object will stand, facing the projector, and lay the board flat on it");
  FABMARK_TRY(show_uniform(*rig.out, {160, 160, 160}).status());
  // The surface's distance from the RGB camera (the paper's d): the board's corners
  // triangulated by the calibrated IR pair, carried into the RGB camera's frame.
  const hal::StrobePulse pulse;
  FABMARK_TRY(rig.ir->arm(pulse));
  auto left = wait_for_still_board(*rig.ir_left, false, "ir_left", options, person, "white surface");
  if (!left) return left.status();
  auto right_frame = grab(*rig.ir_right, left->capture.exposure_start_ns, false, "ir_right");
  if (!right_frame) return right_frame.status();
  auto right = calibration::find_chessboard(right_frame->image, options.board, {}, "ir_right");
  if (!right)
    return Status::error(ErrorCode::not_found,
                         "white surface: ir_left sees the board but ir_right does not: place the surface where both IR "
                         "cameras see it (the object's working volume)");
  const geometry::StereoPair pair{cameras.ir_left.camera, cameras.ir_right.camera, cameras.ir_right.from_ir_left};
  double depth_sum = 0;
  int depth_count = 0;
  for (std::size_t i = 0; i < left->corners.size(); ++i) {
    auto t = geometry::triangulate(pair, left->corners[i], (*right)[i]);
    if (!t) continue;
    depth_sum += cameras.rgb.from_ir_left.apply(t->point_left).z();
    depth_count += 1;
  }
  if (depth_count < static_cast<int>(left->corners.size()) / 2)
    return Status::error(ErrorCode::invalid_argument,
                         "white surface: only %d of %zu board corners triangulated: recalibrate the cameras",
                         depth_count, left->corners.size());
  result.distance_mm = depth_sum / depth_count;
  auto rgb = grab(*rig.rgb, left->capture.exposure_start_ns, true, "rgb");
  if (!rgb) return rgb.status();
  if (auto c = calibration::find_chessboard(rgb->image, options.board, {}, "rgb")) {
    auto pose = calibration::estimate_board_pose(cameras.rgb.camera, *c, options.board, options.square_mm);
    if (pose) result.distance_rgb_mm = pose->apply(calibration::board_points(options.board, options.square_mm)[0]).z();
  }

  person.cue(CalibrationCue::clear_surface, 0, "take the board away; leave the white surface where it is");
  for (int frames = 0;; ++frames) {
    if (frames >= options.max_frames)
      return Status::error(ErrorCode::busy,
                           "white surface: the board is still in the RGB camera's view after %d frames", frames);
    if (person.cancelled()) return calibration_cancelled("white surface");
    auto c = grab(*rig.rgb, 0, true, "rgb");
    if (!c) return c.status();
    if (!calibration::find_chessboard(c->image, options.board, {}, "rgb")) break;
    person.status("white surface: waiting for the board to be taken away");
  }
  const hal::DisplayMode pm = rig.out->mode();
  const auto layout = compensation::GrayCodeLayout::for_projector(pm.width, pm.height);
  auto images = capture_gray_code(rig, layout, person, "white surface");
  if (!images) return images.status();
  compensation::GrayCodeDecodeOptions decode;
  decode.min_contrast = options.gray_min_contrast;
  auto map = compensation::decode_gray_code(
      layout, std::span<const cv::Mat>(images->data(), static_cast<std::size_t>(layout.pattern_count())), decode);
  if (!map) return Status(map.status()).prefix("white surface: ");
  compensation::build_inverse(*map);
  result.decoded_fraction =
      static_cast<double>(map->valid_camera_pixels()) / static_cast<double>(map->camera_width * map->camera_height);
  if (!options.report_dir.empty())
    FABMARK_TRY(
        image::write_image(options.report_dir + "/surface_decoded.png", calibration::decoded_map_picture(*map, {})));
  const double saturated = saturated_fraction((*images)[static_cast<std::size_t>(layout.pattern_count())]);
  if (result.decoded_fraction < options.min_surface_decoded && saturated > 0.05)
    return Status::error(
        ErrorCode::invalid_argument,
        "white surface: Gray code decoded on %.0f%% of the RGB image (%.0f%% needed) and the RGB camera "
        "saturates on %.0f%% of it under the projector's white: lower its exposure or gain (or the "
        "projector's brightness)",
        100 * result.decoded_fraction, 100 * options.min_surface_decoded, 100 * saturated);
  if (result.decoded_fraction < options.min_surface_decoded)
    return Status::error(
        ErrorCode::not_found,
        "white surface: Gray code decoded on %.0f%% of the RGB image (%.0f%% needed): the surface must "
        "fill the camera's view where the object goes; if it does, there is too little contrast: raise "
        "the projector's brightness or lower the ambient light",
        100 * result.decoded_fraction, 100 * options.min_surface_decoded);
  result.map = std::move(*map);

  // The projector's response per channel: each channel alone at nine levels, read
  // in the camera's same channel over the pixels the projector reaches. The light at
  // byte 0 (the projector's black and the room) is E's; above it the reading is
  // normalised to the top level and (v / 255)^gamma fitted.
  double fit_sum = 0;
  for (int c = 0; c < 3; ++c) {
    std::array<double, 9> mean{};
    for (std::size_t k = 0; k < kResponseLevels.size(); ++k) {
      std::array<std::uint8_t, 3> p{0, 0, 0};
      p[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(kResponseLevels[k]);
      auto vblank = show_uniform(*rig.out, p);
      if (!vblank) return vblank.status();
      auto img = grab(*rig.rgb, *vblank, true, "rgb");
      if (!img) return img.status();
      double sum = 0;
      std::size_t n = 0;
      for (int y = 0; y < img->image.rows; y += 2) {
        for (int x = 0; x < img->image.cols; x += 2) {
          if (result.map.projector_of_camera[static_cast<std::size_t>(y) * result.map.camera_width + x] < 0) continue;
          sum += img->image.at<cv::Vec3b>(y, x)[c];
          ++n;
        }
      }
      mean[k] = n ? sum / static_cast<double>(n) : 0;
      person.status("white surface: projector response, channel " + std::to_string(c) + " level " +
                    std::to_string(kResponseLevels[k]));
    }
    const double range = mean.back() - mean.front();
    if (!(range > 8))
      return Status::error(ErrorCode::not_found,
                           "white surface: the RGB camera's channel %d changes by %.1f levels between the projector's "
                           "channel %d off and full: the projector does not reach the surface, or the camera's "
                           "exposure is far too low",
                           c, range, c);
    auto& r = result.response[static_cast<std::size_t>(c)];
    for (std::size_t k = 0; k < mean.size(); ++k) r[k] = (mean[k] - mean.front()) / range;
    // One parameter on [0.2, 5]: a golden-section search on the squared residual.
    const auto cost = [&](double g) {
      double e = 0;
      for (std::size_t k = 1; k + 1 < r.size(); ++k) {
        const double d = r[k] - std::pow(kResponseLevels[k] / 255.0, g);
        e += d * d;
      }
      return e;
    };
    double lo = 0.2, hi = 5.0;
    const double phi = (std::sqrt(5.0) - 1) / 2;
    for (int it = 0; it < 60; ++it) {
      const double a = hi - phi * (hi - lo), b = lo + phi * (hi - lo);
      (cost(a) < cost(b) ? hi : lo) = cost(a) < cost(b) ? b : a;
    }
    result.gamma(c) = 0.5 * (lo + hi);
    fit_sum += cost(result.gamma(c));
  }
  result.response_rms = std::sqrt(fit_sum / (3.0 * (kResponseLevels.size() - 2)));

  // The five uniform projections (paper section 3.4), at the highest level that
  // clips no calibrated pixel: V and E are linear in P, so any level recovers them.
  // Each level is sent through the measured response, so P is linear light.
  rig::RadiometryBlock measured;
  measured.gamma = result.gamma;
  const auto linear = rig::linearising_table(measured);
  compensation::ColourMixingOptions mixing_options;
  for (const int level : {255, 224, 200, 176, 152, 128}) {
    mixing_options.level = static_cast<std::uint8_t>(level);
    std::vector<cv::Mat> five;
    for (int k = 0; k < compensation::kCalibrationColours; ++k) {
      auto p =
          compensation::calibration_projection(static_cast<compensation::CalibrationColour>(k), mixing_options.level);
      for (int c = 0; c < 3; ++c)
        p[static_cast<std::size_t>(c)] = linear[static_cast<std::size_t>(c)][p[static_cast<std::size_t>(c)]];
      auto vblank = show_uniform(*rig.out, p);
      if (!vblank) return vblank.status();
      auto c = grab(*rig.rgb, *vblank, true, "rgb");
      if (!c) return c.status();
      five.push_back(std::move(c->image));
    }
    // Clipped: any channel of the white image at the sensor's top, on over 1 % of the
    // pixels the projector reaches.
    std::size_t clipped = 0, lit = 0;
    for (int y = 0; y < five[0].rows; ++y) {
      for (int x = 0; x < five[0].cols; ++x) {
        if (result.map.projector_of_camera[static_cast<std::size_t>(y) * result.map.camera_width + x] < 0) continue;
        const auto& v = five[0].at<cv::Vec3b>(y, x);
        ++lit;
        clipped += std::max({v[0], v[1], v[2]}) >= mixing_options.saturation_level ? 1 : 0;
      }
    }
    person.status("white surface: five uniform images at level " + std::to_string(level));
    if (clipped * 100 > lit && level > 128) continue;
    auto mixing = compensation::calibrate_colour_mixing(five, cameras.rgb.camera, result.distance_mm, mixing_options);
    if (!mixing) return Status(mixing.status()).prefix("white surface: ");
    result.level = level;
    result.mixing = std::move(*mixing);
    break;
  }
  if (result.mixing.valid_pixels() == 0)
    return Status::error(ErrorCode::not_found,
                         "white surface: V and E calibrated on no pixel: the RGB camera clips even at level 128; lower "
                         "its exposure or gain");
  std::array<std::vector<float>, 12> channels;
  for (std::size_t i = 0; i < result.mixing.valid.size(); ++i) {
    if (!result.mixing.valid[i]) continue;
    for (int k = 0; k < 9; ++k) channels[static_cast<std::size_t>(k)].push_back(result.mixing.V[i](k / 3, k % 3));
    for (int k = 0; k < 3; ++k) channels[static_cast<std::size_t>(9 + k)].push_back(result.mixing.E[i](k));
  }
  for (int k = 0; k < 9; ++k) result.V(k / 3, k % 3) = median(channels[static_cast<std::size_t>(k)]);
  for (int k = 0; k < 3; ++k) result.E(k) = median(channels[static_cast<std::size_t>(9 + k)]);
  person.cue(CalibrationCue::finished, 0, "calibration done: the surface can be taken away");
  return result;
}

}  // namespace fabmark::pipeline
