// SPDX-License-Identifier: MIT
#include "drivers/v4l2/v4l2_controls.hpp"

#include <linux/videodev2.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace fabmark::drivers::v4l2 {
namespace {

// std::nullopt when the control does not exist or is disabled (EINVAL from
// QUERYCTRL is the kernel's documented "no such control").
Result<std::optional<v4l2_queryctrl>> query(Sys& sys, int fd, const char* path, std::uint32_t id) {
  v4l2_queryctrl q{};
  q.id = id;
  if (xioctl(sys, fd, VIDIOC_QUERYCTRL, &q) == -1) {
    if (errno == EINVAL) return std::optional<v4l2_queryctrl>{};
    return sys_error(path, "VIDIOC_QUERYCTRL", errno);
  }
  if ((q.flags & V4L2_CTRL_FLAG_DISABLED) != 0) return std::optional<v4l2_queryctrl>{};
  return std::optional<v4l2_queryctrl>{q};
}

}  // namespace

Status set_control(Sys& sys, int fd, const char* path, std::uint32_t id, std::int32_t value) {
  v4l2_control c{};
  c.id = id;
  c.value = value;
  if (xioctl(sys, fd, VIDIOC_S_CTRL, &c) == -1) {
    Status s = sys_error(path, "VIDIOC_S_CTRL", errno);
    return s.prefix("control 0x%08x = %d: ", id, value);
  }
  return Status::ok();
}

Result<ControlsApplied> apply_controls(Sys& sys, int fd, const char* path, const V4l2Config& config) {
  ControlsApplied applied;
  if (config.manual_exposure) {
    auto q = query(sys, fd, path, V4L2_CID_EXPOSURE_AUTO);
    if (!q) return q.status();
    if (q->has_value()) {
      FABMARK_TRY(set_control(sys, fd, path, V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL));
      applied.auto_exposure_off = true;
    }
  }
  if (config.exposure_us) {
    auto q = query(sys, fd, path, V4L2_CID_EXPOSURE_ABSOLUTE);
    if (!q) return q.status();
    if (q->has_value()) {
      // V4L2_CID_EXPOSURE_ABSOLUTE counts 100 us units; clamp to what the sensor takes.
      const auto& c = **q;
      const int units = std::clamp((*config.exposure_us + 50) / 100, c.minimum, c.maximum);
      FABMARK_TRY(set_control(sys, fd, path, V4L2_CID_EXPOSURE_ABSOLUTE, units));
      applied.exposure = true;
    }
  }
  if (config.gain) {
    // Gain sits in an auto cluster on many sensors: the manual value only holds
    // with auto-gain off, so that goes first.
    auto a = query(sys, fd, path, V4L2_CID_AUTOGAIN);
    if (!a) return a.status();
    if (a->has_value()) FABMARK_TRY(set_control(sys, fd, path, V4L2_CID_AUTOGAIN, 0));
    auto q = query(sys, fd, path, V4L2_CID_GAIN);
    if (!q) return q.status();
    if (q->has_value()) {
      const auto& c = **q;
      FABMARK_TRY(set_control(sys, fd, path, V4L2_CID_GAIN, std::clamp(*config.gain, c.minimum, c.maximum)));
      applied.gain = true;
    }
  }
  return applied;
}

Result<std::uint32_t> find_control(Sys& sys, int fd, const char* path, const char* name) {
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  // Bounded walk: no driver has anywhere near 4096 controls.
  for (int i = 0; i < 4096; ++i) {
    if (xioctl(sys, fd, VIDIOC_QUERYCTRL, &q) == -1) {
      if (errno == EINVAL) break;  // end of the list
      return sys_error(path, "VIDIOC_QUERYCTRL", errno);
    }
    if (std::strncmp(reinterpret_cast<const char*>(q.name), name, sizeof q.name) == 0) return q.id;
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  return Status::error(ErrorCode::not_found, "%s: no control named '%s'", path, name);
}

}  // namespace fabmark::drivers::v4l2
