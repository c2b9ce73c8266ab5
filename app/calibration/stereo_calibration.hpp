// SPDX-License-Identifier: MIT
// Relative pose of two cameras from views of one board seen by both at once:
// IR-left/IR-right, and IR-left/RGB with the same code. The board's pose in the
// first camera and the second camera's pose relative to the first are refined
// by reprojection error in both images (bundle.hpp), with the intrinsics held
// fixed (OpenCV stereoCalibrate's CALIB_FIX_INTRINSIC) or refined jointly.
#pragma once

#include <vector>

#include "app/calibration/board.hpp"
#include "app/calibration/camera_calibration.hpp"
#include "app/geometry/stereo.hpp"
#include "platform/status.hpp"

namespace fabmark::calibration {

struct StereoView {
  BoardCorners first;   // corners in the first (reference) camera
  BoardCorners second;  // the same board at the same moment in the second camera
};

enum class StereoIntrinsics { fixed, refined };

struct StereoCalibration {
  geometry::StereoPair pair;  // left = first camera, right = second; X_second = R X_first + t
  double rms = 0;             // over both images' corners (OpenCV stereoCalibrate's value)
  std::vector<double> view_rms;
  int iterations = 0;
};

// `first` and `second`: calibrated cameras (starting values when `intrinsics`
// is refined). Needs at least one view; three or more for refined intrinsics.
Result<StereoCalibration> calibrate_stereo(const geometry::PinholeCamera& first, const geometry::PinholeCamera& second,
                                           const std::vector<StereoView>& views, BoardSize size, double square,
                                           StereoIntrinsics intrinsics);

}  // namespace fabmark::calibration
