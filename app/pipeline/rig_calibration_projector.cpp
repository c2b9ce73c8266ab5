// SPDX-License-Identifier: MIT
// Step 2 of the calibration on the rig: the projector's own model from Gray code
// on the board at several poses (rig_calibration.hpp).
#include <cstdio>

#include "app/calibration/chessboard_detector.hpp"
#include "app/calibration/projector_calibration.hpp"
#include "app/image/image_io.hpp"
#include "app/pipeline/rig_calibration.hpp"
#include "app/pipeline/rig_calibration_common.hpp"

namespace fabmark::pipeline {

Result<ProjectorResult> calibrate_projector_on_rig(const hal::Rig& rig, CalibrationOperator& person,
                                                   const RigCalibrationOptions& options, const CamerasResult& cameras) {
  const hal::DisplayMode pm = rig.out->mode();
  const hal::CameraMode cm = rig.rgb->mode();
  const auto layout = compensation::GrayCodeLayout::for_projector(pm.width, pm.height);
  compensation::GrayCodeDecodeOptions decode;
  decode.min_contrast = options.gray_min_contrast;
  const calibration::LocalHomographyOptions local;
  ProjectorResult result;
  std::vector<calibration::ProjectorView> views;
  char what[96], line[320];
  for (int k = 0; k < options.projector_poses; ++k) {
    std::snprintf(what, sizeof what, "projector pose %d/%d", k + 1, options.projector_poses);
    std::snprintf(line, sizeof line,
                  "hold the board still where the projector lights it, tilted differently from the last pose (%s); "
                  "keep it still until the patterns stop",
                  what);
    person.cue(CalibrationCue::hold_board, k, line);
    // Two attempts: a board that moved during the patterns is asked for again.
    bool done = false;
    for (int attempt = 0; attempt < 2 && !done; ++attempt) {
      FABMARK_TRY(show_uniform(*rig.out, {255, 255, 255}).status());
      auto before = wait_for_still_board(*rig.rgb, true, "rgb", options, person, what);
      if (!before) return before.status();
      auto images = capture_gray_code(rig, layout, person, what);
      if (!images) return images.status();
      const cv::Mat& white = (*images)[static_cast<std::size_t>(layout.pattern_count())];
      auto after = calibration::find_chessboard(white, options.board, {}, "rgb");
      if (!after || corner_motion_px(before->corners, *after) > options.stillness_px) {
        person.status(std::string(what) + ": the board moved during the patterns; again");
        continue;
      }
      auto map = compensation::decode_gray_code(
          layout, std::span<const cv::Mat>(images->data(), static_cast<std::size_t>(layout.pattern_count())), decode);
      if (!map) return Status(map.status()).prefix("%s: ", what);
      const double fraction = calibration::decoded_fraction_in_board(*after, options.board, *map);
      if (!options.report_dir.empty()) {
        FABMARK_TRY(image::write_image(options.report_dir + "/projector_pose" + std::to_string(k + 1) + "_decoded.png",
                                       calibration::decoded_map_picture(*map, *after)));
      }
      const double saturated = saturated_fraction(white);
      if (fraction < options.min_board_decoded && saturated > 0.05)
        return Status::error(
            ErrorCode::invalid_argument,
            "%s: Gray code decoded on %.0f%% of the board (%.0f%% needed) and the RGB camera saturates "
            "on %.0f%% of the image under the projector's white: lower its exposure or gain (or the "
            "projector's brightness)",
            what, 100 * fraction, 100 * options.min_board_decoded, 100 * saturated);
      if (fraction < options.min_board_decoded)
        return Status::error(ErrorCode::not_found,
                             "%s: Gray code decoded on %.0f%% of the board (%.0f%% needed): too little contrast "
                             "between the patterns and their inverses; raise the projector's brightness or lower the "
                             "ambient light, and hold the board where the projector is in focus",
                             what, 100 * fraction, 100 * options.min_board_decoded);
      auto carried = calibration::corners_in_projector(*after, *map, local, what);
      if (!carried) return Status(carried.status()).prefix("(decoded %.0f%% of the board) ", 100 * fraction);
      views.push_back({*after, carried->projector});
      result.decoded_fraction.push_back(fraction);
      done = true;
    }
    if (!done)
      return Status::error(ErrorCode::busy,
                           "%s: the board moved during the Gray code twice: hold it still (or rest it on something) "
                           "for the %d frames of the sequence",
                           what, layout.pattern_count() + 2);
  }
  if (views.size() < 3)
    return Status::error(ErrorCode::invalid_argument, "projector: %zu poses given, 3 needed for its intrinsics",
                         views.size());
  person.status("projector: Zhang on the carried corners, then the RGB camera / projector pair");
  auto cal = calibration::calibrate_projector(views, options.board, options.square_mm, cm.width, cm.height, pm.width,
                                              pm.height);
  if (!cal) return Status(cal.status()).prefix("projector: ");
  result.projector = cal->stereo.pair.right;
  result.reprojection_px = cal->projector.rms;
  result.stereo_rms_px = cal->stereo.rms;
  // Through the RGB camera's measured pose: X_projector = R_pc X_rgb + t_pc.
  result.from_ir_left = cal->stereo.pair.right_from_left * cameras.rgb.from_ir_left;
  result.optical_centre_offset_mm = cal->stereo.pair.right_from_left.t.norm();
  return result;
}

}  // namespace fabmark::pipeline
