// SPDX-License-Identifier: MIT
// Frames and projections for the offline calibration on the rig: a camera frame
// exposed after a given moment (older frames in the driver's queue are dropped),
// copied out of the driver's buffer; an image shown on the projector, returning
// the vblank from which it is on screen. Offline: these allocate.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>

#include "hal/camera.hpp"
#include "hal/projector.hpp"
#include "platform/status.hpp"

namespace fabmark::pipeline {

struct Capture {
  cv::Mat image;  // CV_8UC1 (grey) or CV_8UC3 (R, G, B)
  MonoNs exposure_start_ns = 0;
};

// The first frame whose exposure starts at or after `not_before_ns`, as 8-bit grey
// or RGB. `name` names the camera in messages.
Result<Capture> grab(hal::Camera& camera, MonoNs not_before_ns, bool colour, const char* name, double timeout_s = 3.0);

// Shows `image` (CV_8UC1 or CV_8UC3 RGB, the projector's size) and waits for the
// flip; returns the vblank time from which it is on screen.
Result<MonoNs> show(hal::Projector& projector, const cv::Mat& image);
Result<MonoNs> show_uniform(hal::Projector& projector, const std::array<std::uint8_t, 3>& rgb);

}  // namespace fabmark::pipeline
