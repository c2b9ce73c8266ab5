// SPDX-License-Identifier: MIT
// A camera that serves frames from images given up front, for unit tests. Slots are
// allocated at construction; wait() and release() never allocate. Frames can be
// made late (timeout) or the device lost, to exercise the caller's fault handling.
#pragma once

#include <atomic>
#include <cstddef>
#include <vector>

#include "hal/camera.hpp"

namespace fabmark::hal {

class FakeCamera final : public Camera {
 public:
  // `images` holds mode.height * stride bytes each, served round-robin.
  // paced: frames arrive at the mode's frame interval on CLOCK_MONOTONIC (wait()
  // sleeps until the next one, stamped with its real exposure time), as a camera
  // replaying recorded frames would deliver them.
  FakeCamera(CameraMode mode, std::vector<std::vector<std::byte>> images, int slots = 4, bool paced = false);

  [[nodiscard]] CameraMode mode() const override { return mode_; }
  Status start() override;
  Status stop() override;
  Result<FrameView> wait(MonoNs deadline_ns) override;
  void release(const FrameView& frame) override;

  // Fault injection for the next waits.
  void fail_next(int count, ErrorCode code) {
    fail_count_ = count;
    fail_code_ = code;
  }
  // Paced mode: the first frame is read out at this CLOCK_MONOTONIC time and every
  // frame_interval after it (a camera triggered from the display's vblank).
  void set_epoch(MonoNs first_readout_ns) { next_frame_ns_ = first_readout_ns; }
  [[nodiscard]] int slots_in_use() const;
  [[nodiscard]] std::uint32_t frames_served() const { return sequence_; }
  // Paced: exposure slots skipped because the reader fell behind. Their images are
  // served later, so from then on a frame's content is that many periods older
  // than its timestamp. Readable from any thread.
  [[nodiscard]] std::uint64_t frames_skipped() const { return skipped_.load(std::memory_order_relaxed); }

 private:
  CameraMode mode_;
  int stride_;
  std::vector<std::vector<std::byte>> images_;
  std::vector<std::vector<std::byte>> slot_pixels_;
  std::vector<bool> slot_busy_;
  bool streaming_ = false;
  std::uint32_t sequence_ = 0;
  std::atomic<std::uint64_t> skipped_{0};
  int fail_count_ = 0;
  ErrorCode fail_code_ = ErrorCode::timeout;
  MonoNs clock_ns_ = 0;
  bool paced_ = false;
  MonoNs next_frame_ns_ = 0;
};

}  // namespace fabmark::hal
