// SPDX-License-Identifier: MIT
// The virtual rig's RGB camera as a hal::Camera: on each wait() it renders the
// object where the trajectory puts it now, lit by what the simulated projector is
// showing (paper eq. (1), rgb_capture.hpp), and hands out an RGB24 frame. It keeps
// its own copy of the world: it runs on the appliance's processing thread while
// the IR cameras render on the capture thread.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "app/sim/frame_slots.hpp"
#include "app/sim/rgb_capture.hpp"
#include "app/sim/sim_devices.hpp"

namespace fabmark::sim {

class SimRgbCamera final : public hal::Camera {
 public:
  static Result<std::unique_ptr<SimRgbCamera>> create(const rig::VirtualWorld& rig, const render::SceneObject& object,
                                                      const Trajectory& trajectory, const SimTiming& timing,
                                                      const SimProjector& projector, std::uint64_t seed);

  [[nodiscard]] hal::CameraMode mode() const override { return mode_; }
  Status start() override;
  Status stop() override;
  Result<hal::FrameView> wait(MonoNs deadline_ns) override;
  void release(const hal::FrameView& frame) override;
  // Object pixels whose colour the sensor clipped in the last frame.
  [[nodiscard]] int clipped() const noexcept { return clipped_; }

 private:
  SimRgbCamera(const rig::VirtualWorld& rig, const render::SceneObject& object, const Trajectory& trajectory,
               const SimTiming& timing, const SimProjector& projector, RgbCapture capture);

  VirtualRig world_;
  const Trajectory& trajectory_;
  const SimTiming& timing_;
  const SimProjector& projector_;
  RgbCapture capture_;
  hal::CameraMode mode_;
  cv::Mat projector_rgb_;
  FrameSlots slots_;
  bool streaming_ = false;
  std::uint32_t sequence_ = 0;
  int clipped_ = 0;
};

}  // namespace fabmark::sim
