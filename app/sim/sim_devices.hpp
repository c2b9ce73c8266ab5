// SPDX-License-Identifier: MIT
// The HAL on the virtual rig: IR cameras that render the object where the
// trajectory puts it at each exposure, a strobe whose pulses decide which
// exposures are lit, and a projector with double buffering and vblanks. In
// real-time mode frames and vblanks arrive at the rig's rate on CLOCK_MONOTONIC;
// otherwise (tests, evaluations) they arrive as fast as they are rendered.
// Frame slots are allocated at construction; wait() and release() never allocate.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <vector>

#include "app/sim/frame_slots.hpp"
#include "app/sim/trajectory.hpp"
#include "app/sim/virtual_rig.hpp"
#include "hal/camera.hpp"
#include "hal/projector.hpp"
#include "hal/rig.hpp"
#include "hal/strobe.hpp"

namespace fabmark::sim {

struct SimTiming {
  bool real_time = true;
  MonoNs start_ns = 0;  // exposure 0 starts here (set by SimRig on construction)
  double frame_interval_s = 1.0 / 60;
};

class SimStrobe final : public hal::Strobe {
 public:
  Status arm(const hal::StrobePulse& pulse) override;
  Status fire(const hal::StrobePulse& pulse) override;
  [[nodiscard]] MonoNs last_pulse_ns() const override { return last_pulse_ns_; }
  // Called by the leading camera as an exposure starts: a pending arm() lights it.
  void latch(std::uint32_t exposure) noexcept {
    armed_[exposure % kHistory] = pending_.exchange(false) ? exposure + 1 : 0;
  }
  [[nodiscard]] bool lit(std::uint32_t exposure) const noexcept { return armed_[exposure % kHistory] == exposure + 1; }

 private:
  static constexpr std::uint32_t kHistory = 64;
  std::atomic<bool> pending_{false};
  std::array<std::uint32_t, kHistory> armed_{};  // exposure + 1 when lit (0 = not lit)
  MonoNs last_pulse_ns_ = 0;
};

class SimCamera final : public hal::Camera {
 public:
  SimCamera(VirtualRig& world, CameraId id, const Trajectory& trajectory, const SimTiming& timing, SimStrobe& strobe,
            std::uint64_t seed, std::atomic<std::uint32_t>* exposure_counter,
            const std::atomic<std::uint32_t>* follow = nullptr, int slots = 4);

  [[nodiscard]] hal::CameraMode mode() const override { return mode_; }
  Status start() override;
  Status stop() override;
  Result<hal::FrameView> wait(MonoNs deadline_ns) override;
  void release(const hal::FrameView& frame) override;

  // Fault injection: the next `count` frames fail with `code` (timeout = late or
  // missing frame, device_lost = unplugged).
  void fail_next(int count, ErrorCode code) noexcept {
    fail_count_ = count;
    fail_code_ = code;
  }
  [[nodiscard]] std::uint32_t sequence() const noexcept { return sequence_; }

 private:
  VirtualRig& world_;
  CameraId id_;
  const Trajectory& trajectory_;
  const SimTiming& timing_;
  SimStrobe& strobe_;
  std::uint64_t seed_;
  std::atomic<std::uint32_t>* exposure_counter_;  // advanced by the camera that leads (IR left)
  const std::atomic<std::uint32_t>* follow_;      // the leader's counter, for the follower (IR right)
  hal::CameraMode mode_;
  FrameSlots slots_;
  bool streaming_ = false;
  std::uint32_t sequence_ = 0;
  int fail_count_ = 0;
  ErrorCode fail_code_ = ErrorCode::timeout;
  cv::Mat render_;
};

class SimProjector final : public hal::Projector {
 public:
  SimProjector(const geometry::PinholeCamera& projector, const SimTiming& timing, int buffers = 2);
  [[nodiscard]] hal::DisplayMode mode() const override { return mode_; }
  Result<hal::BackBuffer> acquire() override;
  Status present(const hal::BackBuffer& buffer) override;
  Status wait_vblank(MonoNs deadline_ns) override;
  [[nodiscard]] MonoNs last_vblank_ns() const override { return last_vblank_ns_; }

  // What is on screen now (XRGB8888 as a CV_8UC4 view), for the RGB camera.
  [[nodiscard]] const cv::Mat& front() const noexcept { return buffers_[static_cast<std::size_t>(front_)]; }
  // The frame that was on screen at `t` (XRGB8888 copied into `out`, CV_8UC4 of the
  // projector's size), the vblank it was shown from and the next flip after it (0:
  // still on screen). False when `t` is older than the history (kHistory flips) or
  // before the first flip. From any thread: the RGB camera reads the frames it
  // exposed after they were shown, on its own thread.
  bool frame_at(MonoNs t, cv::Mat& out, MonoNs& shown_ns, MonoNs& next_flip_ns) const;
  static constexpr std::size_t kHistory = 8;
  void lose_device() noexcept { lost_ = true; }
  [[nodiscard]] int flips() const noexcept { return flips_; }

 private:
  hal::DisplayMode mode_;
  const SimTiming& timing_;
  std::vector<cv::Mat> buffers_;
  int front_ = 0;
  int queued_ = -1;
  int flips_ = 0;
  bool lost_ = false;
  MonoNs last_vblank_ns_ = 0;
  // Every flip's frame and vblank, newest at flips_ - 1 (a copy: the buffer itself
  // is drawn into again two frames later).
  mutable std::mutex history_mutex_;
  std::array<cv::Mat, kHistory> history_;
  std::array<MonoNs, kHistory> history_ns_{};
};

// Owns the world and the devices; hands the pipeline a hal::Rig.
class SimRig {
 public:
  SimRig(rig::VirtualWorld description, render::SceneObject object, Trajectory trajectory, bool real_time,
         std::uint64_t seed);

  [[nodiscard]] hal::Rig rig() noexcept;
  VirtualRig& world() noexcept { return world_; }
  SimCamera& ir_left() noexcept { return *ir_left_; }
  SimCamera& ir_right() noexcept { return *ir_right_; }
  SimStrobe& strobe() noexcept { return strobe_; }
  SimProjector& projector() noexcept { return *projector_; }
  [[nodiscard]] const Trajectory& trajectory() const noexcept { return trajectory_; }
  [[nodiscard]] const SimTiming& timing() const noexcept { return timing_; }
  // The true pose at an exposure's start time.
  [[nodiscard]] geometry::RigidTransform pose_at(MonoNs exposure_start_ns) const;

 private:
  VirtualRig world_;
  Trajectory trajectory_;
  SimTiming timing_;
  std::atomic<std::uint32_t> exposure_counter_{0};
  SimStrobe strobe_;
  std::unique_ptr<SimCamera> ir_left_, ir_right_;
  std::unique_ptr<SimProjector> projector_;
};

}  // namespace fabmark::sim
