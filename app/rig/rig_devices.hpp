// SPDX-License-Identifier: MIT
// The `devices:` section of the rig file: how to open the real cameras, strobe and
// projector. Plain values (no driver types): app/cli turns them into driver
// configurations, so the rig file does not depend on drivers/.
#pragma once

#include <optional>
#include <string>

#include "hal/frame.hpp"

namespace fabmark::rig {

// A V4L2 camera, named by a stable identity: a udev link (/dev/v4l/by-path/...,
// /dev/v4l/by-id/...) or a node, or the card name and bus_info VIDIOC_QUERYCAP
// reports (matched over /dev/video* when `path` is empty).
struct CameraDevice {
  std::string path;
  std::string card;
  std::string bus_info;
  int input = -1;  // VIDIOC_S_INPUT before the format; -1 keeps the current one
  hal::CameraMode mode;
  int buffers = 4;
  std::optional<int> exposure_us;
  std::optional<int> gain;
};

enum class TriggerMode : std::uint8_t {
  free_running,  // cameras run on their own clock; the strobe is lit once per captured pair
  external,      // the trigger line starts each exposure (cameras in external-trigger mode)
};

// The IR illuminator on a GPIO line, optionally with a camera trigger line.
struct StrobeDevice {
  std::string chip = "gpiochip0";  // chip name (gpiochipN), path or label
  std::string line;                // line name (or empty with `offset`)
  int offset = -1;
  bool active_low = false;
  std::string trigger_line;
  int trigger_offset = -1;
  TriggerMode trigger_mode = TriggerMode::free_running;
  double width_ms = 2.0;
  double delay_ms = 0.0;
};

struct ProjectorDevice {
  std::string card = "/dev/dri/card0";
  std::string connector;  // "HDMI-A-1"; empty: the first connected one
  int width = 0;          // 0: the connector's preferred mode
  int height = 0;
  double refresh_hz = 0;
  int buffers = 2;
  bool atomic = true;
};

struct RigDevices {
  std::optional<CameraDevice> ir_left;
  std::optional<CameraDevice> ir_right;
  std::optional<CameraDevice> rgb;
  std::optional<StrobeDevice> strobe;
  std::optional<ProjectorDevice> projector;
};

// "GREY", "Y10", "Y12", "Y16", "YUYV", "RGB3" (or "RGB24"), "BGR3" (or "BGR24").
std::optional<hal::PixelFormat> parse_pixel_format(const std::string& name) noexcept;
const char* pixel_format_name(hal::PixelFormat format) noexcept;

}  // namespace fabmark::rig
