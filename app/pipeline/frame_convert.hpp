// SPDX-License-Identifier: MIT
// Camera frames in the formats V4L2 cameras deliver, turned into what the stages
// compute on: 8-bit grey for the IR tracker, 8-bit RGB for the closed loop. Each
// conversion writes a caller-owned buffer of the frame's size (no allocation), or
// wraps the driver's buffer when no conversion is needed.
#pragma once

#include <opencv2/core.hpp>

#include "hal/frame.hpp"
#include "platform/status.hpp"

namespace fabmark::pipeline {

// Whether the closed loop can read `format`: RGB24, BGR24 or YUYV; grey formats are
// refused (the compensation needs colour).
Status rgb_format_supported(hal::PixelFormat format, const char* camera);

// 8-bit grey view of `frame` (the tracker reads every format the HAL names: the
// luminance formats, YUYV's Y samples, RGB/BGR's luma): a header over the driver's buffer for GREY, else the
// conversion into `scratch` (CV_8UC1 of the frame's size, allocated by the caller).
cv::Mat to_grey8(const hal::FrameView& frame, cv::Mat& scratch);
// 8-bit RGB (R, G, B byte order) copy of `frame` into `out` (CV_8UC3 of the frame's
// size). False when the format cannot be converted (see rgb_format_supported).
bool to_rgb8(const hal::FrameView& frame, cv::Mat& out);

}  // namespace fabmark::pipeline
