// SPDX-License-Identifier: MIT
// V4L2 controls: exposure and gain set by hand, auto-exposure off, and lookup of
// driver-private controls by name (vivid's "Loop Video" on the bench).
#pragma once

#include <cstdint>
#include <optional>

#include "drivers/sys/sys.hpp"
#include "drivers/v4l2/v4l2_config.hpp"

namespace fabmark::drivers::v4l2 {

// Which controls the camera had; missing controls are skipped, not errors, because
// many sensors fix exposure in firmware (the rig file says what is expected).
struct ControlsApplied {
  bool auto_exposure_off = false;
  bool exposure = false;
  bool gain = false;
};

Result<ControlsApplied> apply_controls(Sys& sys, int fd, const char* path, const V4l2Config& config);

// Control id whose name is `name`, walking the list with V4L2_CTRL_FLAG_NEXT_CTRL.
Result<std::uint32_t> find_control(Sys& sys, int fd, const char* path, const char* name);
Status set_control(Sys& sys, int fd, const char* path, std::uint32_t id, std::int32_t value);

}  // namespace fabmark::drivers::v4l2
