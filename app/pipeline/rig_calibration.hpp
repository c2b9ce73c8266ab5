// SPDX-License-Identifier: MIT
// Calibration of the whole rig on the rig, through the HAL (paper section 3,
// "Overview"; the devices may be the real drivers or the virtual rig):
//   1. cameras: IR-left, IR-right (strobe on) and RGB capture a chessboard the
//      person holds; a view is kept when the board is still and has moved since the
//      last one; Zhang per camera, then one joint refinement of the three cameras'
//      intrinsics and poses relative to IR-left (bundle.hpp).
//   2. projector: Gray code with inverses projected onto the board held still at
//      several poses, decoded in the RGB camera; the corners carried into the
//      projector by local homographies (Moreno and Taubin 2012) give the
//      projector's intrinsics, distortion and pose.
//   3. surface: the board laid on the white surface gives its distance (IR stereo
//      triangulation); with the board gone, Gray code gives the RGB-camera-to-
//      projector pixel map of the coaxial rig and the five uniform images give V
//      and E per pixel (paper section 3.4).
// Each step returns what it measured with its residuals; what to tell the person
// goes through CalibrationOperator, so the same code drives a terminal or the
// virtual rig's scripted person.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "app/calibration/board.hpp"
#include "app/calibration/camera_calibration.hpp"
#include "app/compensation/colour_mixing.hpp"
#include "app/compensation/pixel_map.hpp"
#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "hal/rig.hpp"
#include "platform/status.hpp"

namespace fabmark::pipeline {

enum class CalibrationCue : std::uint8_t {
  show_board,        // wave the board through varied poses in view of the cameras
  hold_board,        // hold it still where the projector lights it (`index`: the pose)
  board_on_surface,  // put the white surface where the object goes, the board flat on it
  clear_surface,     // take the board away, leave the white surface
  finished,
};

class CalibrationOperator {
 public:
  virtual ~CalibrationOperator() = default;
  // What the person should do now, and the sentence that says it.
  virtual void cue(CalibrationCue cue, int index, const std::string& instruction) = 0;
  // A live status line (views kept, coverage, the pattern being shown), often.
  virtual void status(const std::string& line) = 0;
  // True when the calibration must stop now (a signal, the person gave up): every
  // step checks it at each frame and returns ErrorCode::cancelled.
  [[nodiscard]] virtual bool cancelled() const { return false; }
  // True once the person says the board views so far will do (a key on the
  // terminal): the camera step then stops adding views as soon as it has the
  // fewest it can calibrate from, instead of waiting for its coverage targets.
  [[nodiscard]] virtual bool enough_views() { return false; }
};

// The status a step returns when person.cancelled().
Status calibration_cancelled(const char* step);

struct RigCalibrationOptions {
  calibration::BoardSize board{9, 7};
  double square_mm = 20;
  int views = 12;           // board views to keep for the cameras
  int projector_poses = 4;  // board poses for the projector's own model (0: skip)
  // Give up after this many frames of the cameras without the step's goal.
  int max_frames = 1500;
  double stillness_px = 0.6;  // corner motion (RMS, px) between two frames below which the board is still
  double new_view_px = 40;    // mean corner displacement since the last kept view for a new one
  double min_coverage = 0.6;  // share of each IR image's 4 x 4 cells that corners reached
  // Gray code must decode on this share of the board (projector step): its black
  // squares reflect ~5 % and fall below the contrast threshold, so half the board is
  // about the most that decodes (the real captures in shared/data decode 35-51 %).
  double min_board_decoded = 0.3;
  double min_surface_decoded = 0.5;  // ... and of the RGB image on the white surface
  double gray_min_contrast = 4;      // grey levels between a pattern and its inverse (gray_code.hpp)
  std::string report_dir;            // pictures: coverage, residuals, decoded maps (empty: none);
                                     // coverage_live.png there is rewritten at each view kept
};

struct CameraResult {
  geometry::PinholeCamera camera;
  geometry::RigidTransform from_ir_left;  // identity for IR-left
  double rms_px = 0;                      // its corners' RMS in the joint refinement
  double zhang_rms_px = 0;                // its own Zhang fit
  int views = 0;
  double coverage = 0;  // share of the 4 x 4 image cells its kept corners reached
};

struct CamerasResult {
  CameraResult ir_left, ir_right, rgb;
  double joint_rms_px = 0;
  double stereo_rms_px = 0;  // IR-left/IR-right pairs alone, intrinsics fixed (OpenCV stereoCalibrate's value)
  int frames = 0;            // frames read
  int tilt_directions = 0;   // of 4 (left, right, up, down) the kept boards leaned towards
};

struct ProjectorResult {
  geometry::PinholeCamera projector;
  geometry::RigidTransform from_ir_left;
  double reprojection_px = 0;            // the projector's own corners' RMS (Zhang on the carried corners)
  double stereo_rms_px = 0;              // the RGB camera / projector joint fit
  std::vector<double> decoded_fraction;  // per pose, inside the board
  double optical_centre_offset_mm = 0;   // projector centre from the RGB camera's: ~0 on a coaxial rig
};

struct SurfaceResult {
  compensation::PixelMap map;
  compensation::ColourMixing mixing;
  double distance_mm = 0;                           // the surface from the RGB camera, from IR stereo
  double distance_rgb_mm = 0;                       // the same from the board's pose in the RGB camera (a cross-check)
  double decoded_fraction = 0;                      // of the RGB image, on the surface
  int level = 255;                                  // the five images' lit level (lowered until nothing clipped)
  Eigen::Matrix3d V = Eigen::Matrix3d::Identity();  // per-channel medians of the per-pixel fit
  Eigen::Vector3d E = Eigen::Vector3d::Zero();
  // The projector's response per channel (rig_file.hpp: byte v gives (v / 255)^gamma
  // above black), and the normalised readings it was fitted to, at kResponseLevels.
  Eigen::Vector3d gamma = Eigen::Vector3d::Ones();
  std::array<std::array<double, 9>, 3> response{};
  double response_rms = 0;  // of the fit, in units of the channel's range
};
inline constexpr std::array<int, 9> kResponseLevels = {0, 32, 64, 96, 128, 160, 192, 224, 255};

Result<CamerasResult> calibrate_cameras_on_rig(const hal::Rig& rig, CalibrationOperator& person,
                                               const RigCalibrationOptions& options);
Result<ProjectorResult> calibrate_projector_on_rig(const hal::Rig& rig, CalibrationOperator& person,
                                                   const RigCalibrationOptions& options, const CamerasResult& cameras);
Result<SurfaceResult> calibrate_surface_on_rig(const hal::Rig& rig, CalibrationOperator& person,
                                               const RigCalibrationOptions& options, const CamerasResult& cameras);

}  // namespace fabmark::pipeline
