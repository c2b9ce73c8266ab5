// SPDX-License-Identifier: MIT
#include "app/sim/sim_rgb_camera.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "platform/allocation_counter.hpp"

namespace fabmark::sim {
namespace {
// The printed object's base colour (white filament, slightly warm): A = albedo x base.
const Eigen::Vector3f kBaseColour(0.95f, 0.93f, 0.90f);
}  // namespace

Result<std::unique_ptr<SimRgbCamera>> SimRgbCamera::create(const rig::VirtualWorld& rig,
                                                           const render::SceneObject& object,
                                                           const Trajectory& trajectory, const SimTiming& timing,
                                                           const SimProjector& projector, std::uint64_t seed) {
  auto capture = RgbCapture::create(rig, seed);
  if (!capture) return capture.status();
  return std::unique_ptr<SimRgbCamera>(
      new SimRgbCamera(rig, object, trajectory, timing, projector, std::move(*capture)));
}

SimRgbCamera::SimRgbCamera(const rig::VirtualWorld& rig, const render::SceneObject& object,
                           const Trajectory& trajectory, const SimTiming& timing, const SimProjector& projector,
                           RgbCapture capture)
    : world_(rig, object),
      trajectory_(trajectory),
      timing_(timing),
      projector_(projector),
      capture_(std::move(capture)),
      mode_{rig.rgb.width, rig.rgb.height, hal::PixelFormat::rgb24, timing.frame_interval_s},
      projector_rgb_(rig.projector.height, rig.projector.width, CV_8UC3),
      slots_(2, rig.rgb.height, rig.rgb.width, CV_8UC3) {}

Status SimRgbCamera::start() {
  streaming_ = true;
  return Status::ok();
}

Status SimRgbCamera::stop() {
  streaming_ = false;
  return Status::ok();
}

Result<hal::FrameView> SimRgbCamera::wait(MonoNs) {
  if (!streaming_) return Status::error(ErrorCode::invalid_argument, "sim rgb camera: wait() before start()");
  const auto slot = slots_.free_slot("sim rgb camera");
  if (!slot) return slot.status();
  // The rendering stands in for the sensor; its allocations are not the appliance's.
  const AllocationCounter::Exempt simulator;
  const MonoNs now = monotonic_now_ns();
  world_.set_pose(trajectory_.at(static_cast<double>(now - timing_.start_ns) * 1e-9));
  cv::cvtColor(projector_.front(), projector_rgb_, cv::COLOR_BGRA2RGB);  // XRGB8888 in memory is B, G, R, X
  RgbCaptureStats stats;
  FABMARK_TRY(capture_.capture(world_.surface(CameraId::rgb), kBaseColour, projector_rgb_, slots_.image(*slot), stats));
  clipped_ = stats.clipped_pixels;
  return slots_.hand_out(*slot, hal::PixelFormat::rgb24, now, sequence_++);
}

void SimRgbCamera::release(const hal::FrameView& frame) { slots_.release(frame); }

}  // namespace fabmark::sim
