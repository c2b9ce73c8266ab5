// SPDX-License-Identifier: MIT
// What a V4L2 camera is asked for: the device, the format, the buffers, the
// exposure and how hard to try when the device disappears (drivers/README.md).
#pragma once

#include <optional>
#include <string>

#include "hal/frame.hpp"
#include "platform/clock.hpp"

namespace fabmark::drivers::v4l2 {

struct V4l2Config {
  // A node (/dev/video0) or a stable name (/dev/v4l/by-id/..., /dev/v4l/by-path/...);
  // stable names are udev symlinks, opened as given so a reopen after a replug
  // finds the same camera even if its /dev/videoN number changed.
  std::string path;
  int input = -1;        // VIDIOC_S_INPUT before the format (capture cards, vivid's HDMI input); -1 keeps the current
  hal::CameraMode mode;  // width, height, format, frame interval
  int buffer_count = 4;  // mmap buffers requested (the driver may give more)
  int min_buffers = 2;   // fewer than this from REQBUFS is an error
  std::optional<int> exposure_us;           // manual exposure, if the camera has the control
  std::optional<int> gain;                  // analogue gain, driver units
  bool manual_exposure = true;              // turn auto-exposure off where the camera has it
  MonoNs reopen_backoff_ns = ms_to_ns(20);  // first wait after the device is lost
  MonoNs reopen_backoff_max_ns = ms_to_ns(1000);
};

}  // namespace fabmark::drivers::v4l2
