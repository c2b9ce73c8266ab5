// SPDX-License-Identifier: MIT
// The camera interface: V4L2 IR and RGB cameras and the virtual rig's cameras.
#pragma once

#include "hal/frame.hpp"
#include "platform/status.hpp"

namespace fabmark::hal {

class Camera {
 public:
  virtual ~Camera() = default;

  [[nodiscard]] virtual CameraMode mode() const = 0;
  virtual Status start() = 0;
  virtual Status stop() = 0;

  // Blocks until a frame is ready or the CLOCK_MONOTONIC deadline passes
  // (ErrorCode::timeout). ErrorCode::device_lost means close and reopen.
  // Each returned frame holds a driver slot until release().
  virtual Result<FrameView> wait(MonoNs deadline_ns) = 0;
  virtual void release(const FrameView& frame) = 0;
};

}  // namespace fabmark::hal
