// SPDX-License-Identifier: MIT
// The rig calibration file: one YAML block per camera (ir_left, ir_right, rgb)
// with OpenCV's calibration-output keys, read and written with cv::FileStorage
// so OpenCV programs can read it too. Every key is documented, with an example,
// in app/calibration/README.md. Writing is atomic: a failed or interrupted
// write leaves the previous file in place.
#pragma once

#include <optional>
#include <string>

#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "platform/status.hpp"

namespace fabmark::calibration {

struct RigCamera {
  geometry::PinholeCamera camera;         // camera_matrix, distortion_coefficients, image_size
  geometry::RigidTransform from_ir_left;  // R, T: X_this = R X_ir_left + T (identity for ir_left)
  double rms = 0;                         // reprojection_error: sqrt(mean squared px) of its calibration
  int views = 0;                          // views_used
  bool pose_calibrated = false;           // pose_calibrated: R, T measured (always for ir_left, the reference)
};

struct Rig {
  std::optional<RigCamera> ir_left;
  std::optional<RigCamera> ir_right;
  std::optional<RigCamera> rgb;
  double square_size = 1;  // board square, the unit of every T (millimetres in practice)
  double stereo_rms = 0;   // ir_left/ir_right stereo reprojection error, 0 when not calibrated
  double rgb_rms = 0;      // ir_left/rgb stereo reprojection error, 0 when not calibrated
};

// YAML text of a rig (what write_rig stores).
Result<std::string> format_rig(const Rig& rig);
Status write_rig(const std::string& path, const Rig& rig);

// Reads and checks a rig file. Messages name the file and the key, e.g.
// "rig.yaml: ir_right/camera_matrix: expected a 3x3 matrix with fx, fy > 0".
Result<Rig> read_rig(const std::string& path);
Result<Rig> parse_rig(const std::string& text, const std::string& name);

}  // namespace fabmark::calibration
