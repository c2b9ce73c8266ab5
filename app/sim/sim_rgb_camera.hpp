// SPDX-License-Identifier: MIT
// The virtual rig's RGB camera as a hal::Camera, with the timing of a real one: it
// exposes on its own clock (its rate need not be the projector's, and its exposures
// are not aligned with the vblank), sees the object where the trajectory puts it
// at the exposure's middle, lit by the projector frame(s) on screen during the
// exposure (paper eq. (1), rgb_capture.hpp; an exposure across a flip mixes the
// two frames by their shares of it), and delivers the frame a readout latency after
// the exposure ended. FrameView::exposure_start_ns and exposure_ns say when it was
// exposed; nothing else tells the appliance which projector frame it saw.
//
// Real time: a thread of its own renders each exposure once it has ended, and
// wait() only hands out frames whose delivery time has come (a render slower than
// the rate skips exposures, counted). Otherwise (tests, evaluations) time is the
// projector's vblank grid: wait() renders, on the caller's thread, the next
// exposure whose delivery time the last vblank has reached, or times out.
#pragma once

#include <functional>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>
#include <vector>

#include "app/sim/rgb_capture.hpp"
#include "app/sim/sim_devices.hpp"

namespace fabmark::sim {

struct RgbCameraTiming {
  // 15 Hz: the virtual RGB render (about 40 ms for 1280 x 960 on this class of
  // CPU) then takes 60 % of one core, leaving the rest to the appliance and the IR
  // cameras on a 2-core machine. The compensation pairs frames by timestamp, so
  // the rate need not be the projector's.
  double frame_interval_s = 1.0 / 15;
  double exposure_s = 1.0 / 60;  // a fixed manual exposure
  // The first exposure starts this long after the rig's clock origin (the
  // projector's vblank grid): 4.7 ms, so exposures fall across flips.
  double phase_s = 0.0047;
  // Readout and transfer after the exposure ends (a USB camera: about a frame).
  double latency_s = 0.025;
};

class SimRgbCamera final : public hal::Camera {
 public:
  static Result<std::unique_ptr<SimRgbCamera>> create(const rig::VirtualWorld& rig, const render::SceneObject& object,
                                                      const Trajectory& trajectory, const SimTiming& timing,
                                                      const SimProjector& projector, std::uint64_t seed,
                                                      const RgbCameraTiming& camera_timing = {});
  ~SimRgbCamera() override;
  SimRgbCamera(const SimRgbCamera&) = delete;
  SimRgbCamera& operator=(const SimRgbCamera&) = delete;

  [[nodiscard]] hal::CameraMode mode() const override { return mode_; }
  Status start() override;
  Status stop() override;
  Result<hal::FrameView> wait(MonoNs deadline_ns) override;
  void release(const hal::FrameView& frame) override;
  // Object pixels whose colour the sensor clipped in the last frame.
  [[nodiscard]] int clipped() const noexcept { return clipped_.load(std::memory_order_relaxed); }
  // Exposures never delivered: the render fell behind, or every slot was held.
  [[nodiscard]] std::uint64_t skipped() const noexcept { return skipped_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t delivered() const noexcept { return delivered_.load(std::memory_order_relaxed); }
  [[nodiscard]] const RgbCameraTiming& camera_timing() const noexcept { return camera_timing_; }
  // A further printed object in view, following `motion` (model -> IR-left at a
  // time on the trajectory's clock, seconds); before start().
  void add_object(render::SceneObject object, std::function<geometry::RigidTransform(double)> motion) {
    world_.add_object(std::move(object), std::move(motion));
  }
  // A hand in the way (occluder.hpp), on the trajectory's clock; before start().
  void set_occluder(std::optional<Occluder> occluder) {
    if (occluder) capture_.set_occluder_colour(occluder->albedo_rgb);
    world_.set_occluder(std::move(occluder));
  }

 private:
  enum class SlotState : std::uint8_t { free, ready, held };
  struct Slot {
    cv::Mat image;  // CV_8UC3 RGB
    SlotState state = SlotState::free;
    MonoNs exposure_start_ns = 0, deliver_ns = 0;
    std::uint32_t sequence = 0;
  };

  SimRgbCamera(const rig::VirtualWorld& rig, const render::SceneObject& object, const Trajectory& trajectory,
               const SimTiming& timing, const SimProjector& projector, RgbCapture capture,
               const RgbCameraTiming& camera_timing);
  [[nodiscard]] MonoNs exposure_start(std::uint64_t n) const noexcept;
  // Renders exposure n into `out`; false if the projector's history no longer (or
  // not yet) holds the frames it saw.
  bool render_exposure(std::uint64_t n, cv::Mat& out);
  void run_thread();
  Result<hal::FrameView> hand_out(Slot& slot, std::size_t index);

  VirtualRig world_;
  const Trajectory& trajectory_;
  const SimTiming& timing_;
  const SimProjector& projector_;
  RgbCapture capture_;
  RgbCameraTiming camera_timing_;
  hal::CameraMode mode_;
  cv::Mat shown_[2], second_rgb_, projector_rgb_;
  std::mutex mutex_;  // the slots' states (the simulator's stand-in for a driver's queue lock)
  std::condition_variable wake_;
  std::vector<Slot> slots_;
  std::uint64_t next_exposure_ = 0;
  std::uint32_t sequence_ = 0;
  bool streaming_ = false;
  bool quit_ = false;
  std::thread thread_;
  std::atomic<int> clipped_{0};
  std::atomic<std::uint64_t> skipped_{0}, delivered_{0};
};

}  // namespace fabmark::sim
