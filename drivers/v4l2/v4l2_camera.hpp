// SPDX-License-Identifier: MIT
// A V4L2 capture device as a hal::Camera: format negotiated at open, mmap
// streaming, poll with a deadline, sequence gaps counted as drops, and recovery
// from unplug (ENODEV): the device is closed and wait() reopens it with
// exponential back-off, so the pipeline only ever sees device_lost then frames.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "drivers/sys/sys.hpp"
#include "drivers/v4l2/v4l2_config.hpp"
#include "drivers/v4l2/v4l2_controls.hpp"
#include "hal/camera.hpp"

namespace fabmark::drivers::v4l2 {

struct CaptureStats {
  std::uint64_t frames = 0;   // frames handed out
  std::uint64_t dropped = 0;  // frames the kernel skipped (sequence gaps)
  std::uint64_t reopens = 0;  // successful recoveries from device loss
  std::uint64_t reopen_attempts = 0;
};

class V4l2Camera final : public hal::Camera {
 public:
  using FrameView = hal::FrameView;
  // VIDEO_MAX_FRAME in the kernel: no driver hands out more buffers.
  static constexpr int kMaxSlots = 32;

  // Opens, negotiates and maps the buffers; streaming starts with start().
  static Result<std::unique_ptr<V4l2Camera>> open(Sys& sys, const V4l2Config& config);
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  [[nodiscard]] hal::CameraMode mode() const override { return mode_; }
  Status start() override;
  Status stop() override;
  // On device loss: returns device_lost once, then each later call tries to
  // reopen (waiting out the back-off, never past the deadline) before waiting.
  Result<FrameView> wait(MonoNs deadline_ns) override;
  void release(const FrameView& frame) override;

  [[nodiscard]] const CaptureStats& stats() const noexcept { return stats_; }
  [[nodiscard]] int buffer_count() const noexcept { return buffer_count_; }
  [[nodiscard]] const char* card() const noexcept { return card_; }
  [[nodiscard]] const ControlsApplied& controls() const noexcept { return controls_; }
  [[nodiscard]] bool lost() const noexcept { return lost_; }
  // The open descriptor (the bench sets driver-private controls through it).
  [[nodiscard]] int fd() const noexcept { return fd_.get(); }

 private:
  struct Slot {
    Mapping map;
    bool queued = false;
    bool held = false;  // handed to the pipeline, not yet released
    std::uint32_t generation = 0;
  };

  V4l2Camera(Sys& sys, V4l2Config config);
  Status open_device();
  Status negotiate_format();
  // "GREY, YUYV": what VIDIOC_ENUM_FMT lists, for the message when a format is refused.
  void offered_formats(char* out, std::size_t cap) const;
  Status negotiate_interval();
  Status map_buffers();
  void close_device() noexcept;
  Status queue(int index);
  Status stream_on();
  Result<FrameView> dequeue();
  Status reopen(MonoNs deadline_ns);
  Status lose(const Status& why);
  // ENODEV: unplugged. EIO from QBUF or DQBUF: the driver broke the stream
  // (vb2_queue_error; a USB camera's transfer error) and only closing it
  // recovers. Either way the caller lose()s the device and reopens with back-off.
  [[nodiscard]] bool stream_broken(const Status& s) const noexcept {
    return s.code() == ErrorCode::device_lost || buffer_errno_ == EIO;
  }
  [[nodiscard]] const char* path() const noexcept { return config_.path.c_str(); }

  Sys& sys_;
  V4l2Config config_;
  hal::CameraMode mode_;
  int stride_ = 0;
  std::uint32_t image_bytes_ = 0;
  UniqueFd fd_;
  std::array<Slot, kMaxSlots> slots_;
  // Buffers still held by the pipeline when the device was lost: the mapping
  // outlives the closed descriptor so the pipeline's view stays readable.
  std::array<Slot, kMaxSlots> retired_;
  int buffer_count_ = 0;
  std::uint32_t generation_ = 0;
  bool streaming_ = false;  // what the caller asked for (start/stop)
  bool lost_ = false;
  int buffer_errno_ = 0;  // errno of the last VIDIOC_QBUF or VIDIOC_DQBUF, 0 when it worked
  MonoNs backoff_ns_ = 0;
  MonoNs next_reopen_ns_ = 0;
  Status last_loss_;   // the newest failure: the loss or a failed reopen after it
  Status loss_cause_;  // what lost the device
  std::uint64_t attempts_since_loss_ = 0;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  CaptureStats stats_;
  ControlsApplied controls_;
  char card_[32] = {};
};

}  // namespace fabmark::drivers::v4l2
