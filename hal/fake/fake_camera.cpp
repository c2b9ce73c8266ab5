// SPDX-License-Identifier: MIT
#include "hal/fake/fake_camera.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace fabmark::hal {

FakeCamera::FakeCamera(CameraMode mode, std::vector<std::vector<std::byte>> images, int slots, bool paced)
    : mode_(mode),
      stride_(mode.width * bytes_per_pixel(mode.format)),
      images_(std::move(images)),
      slot_pixels_(static_cast<std::size_t>(std::max(slots, 1)),
                   std::vector<std::byte>(static_cast<std::size_t>(stride_) * static_cast<std::size_t>(mode.height))),
      slot_busy_(slot_pixels_.size(), false),
      paced_(paced) {}

Status FakeCamera::start() {
  if (images_.empty()) return Status::error(ErrorCode::invalid_argument, "fake camera: no images to serve");
  streaming_ = true;
  return Status::ok();
}

Status FakeCamera::stop() {
  streaming_ = false;
  return Status::ok();
}

Result<FrameView> FakeCamera::wait(MonoNs deadline_ns) {
  if (!streaming_) return Status::error(ErrorCode::invalid_argument, "fake camera: wait() before start()");
  if (fail_count_ > 0) {
    --fail_count_;
    ++sequence_;  // the driver counted a frame we never saw: a sequence gap
    return Status::error(fail_code_, "fake camera: injected %s", to_string(fail_code_).data());
  }
  const auto free_slot = std::find(slot_busy_.begin(), slot_busy_.end(), false);
  if (free_slot == slot_busy_.end()) {
    return Status::error(ErrorCode::busy, "fake camera: all %zu slots held; release() frames", slot_busy_.size());
  }
  const auto slot = static_cast<std::size_t>(free_slot - slot_busy_.begin());
  if (paced_) {
    const auto period = static_cast<MonoNs>(mode_.frame_interval_s * 1e9);
    const MonoNs now = monotonic_now_ns();
    if (next_frame_ns_ == 0) next_frame_ns_ = now;
    // Fell behind: the frames in between were never read out; keep the phase.
    if (next_frame_ns_ + period < now) {
      const MonoNs behind = (now - next_frame_ns_) / period;
      next_frame_ns_ += behind * period;
      skipped_.fetch_add(static_cast<std::uint64_t>(behind), std::memory_order_relaxed);
    }
    if (next_frame_ns_ > deadline_ns)
      return Status::error(ErrorCode::timeout, "fake camera: no frame before the deadline");
    const timespec ts{static_cast<time_t>(next_frame_ns_ / 1'000'000'000),
                      static_cast<long>(next_frame_ns_ % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    clock_ns_ = next_frame_ns_ - period;  // exposure started one interval before read-out
    next_frame_ns_ += period;
  } else {
    clock_ns_ = std::max(clock_ns_ + static_cast<MonoNs>(mode_.frame_interval_s * 1e9), deadline_ns - 1);
  }
  const auto& src = images_[sequence_ % images_.size()];
  auto& dst = slot_pixels_[slot];
  std::memcpy(dst.data(), src.data(), std::min(src.size(), dst.size()));
  slot_busy_[slot] = true;
  FrameView f;
  f.pixels = std::span<const std::byte>(dst.data(), dst.size());
  f.width = mode_.width;
  f.height = mode_.height;
  f.stride = stride_;
  f.format = mode_.format;
  f.exposure_start_ns = clock_ns_;
  f.sequence = sequence_++;
  f.slot = static_cast<int>(slot);
  return f;
}

void FakeCamera::release(const FrameView& frame) {
  if (frame.slot >= 0 && static_cast<std::size_t>(frame.slot) < slot_busy_.size()) {
    slot_busy_[static_cast<std::size_t>(frame.slot)] = false;
  }
}

int FakeCamera::slots_in_use() const {
  return static_cast<int>(std::count(slot_busy_.begin(), slot_busy_.end(), true));
}

}  // namespace fabmark::hal
