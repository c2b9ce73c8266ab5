// SPDX-License-Identifier: MIT
// What the steps of the calibration on the rig share (rig_calibration.hpp):
// board motion, waiting for a still board, the Gray-code sequence through the
// projector into the RGB camera.
#pragma once

#include <string>
#include <vector>

#include "app/calibration/camera_calibration.hpp"
#include "app/compensation/gray_code.hpp"
#include "app/pipeline/rig_calibration.hpp"
#include "app/pipeline/rig_capture.hpp"

namespace fabmark::pipeline {

// RMS displacement of corresponding corners, px (infinite when the counts differ).
double corner_motion_px(const calibration::BoardCorners& a, const calibration::BoardCorners& b);

struct StillBoard {
  Capture capture;
  calibration::BoardCorners corners;
  int frames = 0;  // frames read to get here
};

// Reads `camera` until the board is found at the same place (within
// options.stillness_px) in two consecutive frames. `what` says in the failure
// which pose the person was asked for.
Result<StillBoard> wait_for_still_board(hal::Camera& camera, bool colour, const char* name,
                                        const RigCalibrationOptions& options, CalibrationOperator& person,
                                        const std::string& what);

// The share of pixels at the sensor's top (254 or more of 255).
double saturated_fraction(const cv::Mat& grey);

// Projects the Gray-code patterns and their inverses, then white and black, and
// returns the RGB camera's frame of each (exposed after its vblank), as grey.
Result<std::vector<cv::Mat>> capture_gray_code(const hal::Rig& rig, const compensation::GrayCodeLayout& layout,
                                               CalibrationOperator& person, const std::string& what);

}  // namespace fabmark::pipeline
