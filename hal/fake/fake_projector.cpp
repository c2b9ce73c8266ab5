// SPDX-License-Identifier: MIT
#include "hal/fake/fake_projector.hpp"

#include <algorithm>
#include <cerrno>
#include <ctime>

namespace fabmark::hal {

FakeProjector::FakeProjector(DisplayMode mode, int buffers, bool paced)
    : mode_(mode),
      stride_(mode.width * 4),
      buffers_(
          static_cast<std::size_t>(std::max(buffers, 2)),
          std::vector<std::byte>(static_cast<std::size_t>(mode.width) * 4 * static_cast<std::size_t>(mode.height))),
      paced_(paced) {}

Result<BackBuffer> FakeProjector::acquire() {
  if (lost_) return Status::error(ErrorCode::device_lost, "fake projector: device lost");
  for (int i = 0; i < static_cast<int>(buffers_.size()); ++i) {
    if (i == front_ || i == queued_) continue;
    auto& b = buffers_[static_cast<std::size_t>(i)];
    return BackBuffer{std::span<std::byte>(b.data(), b.size()), mode_.width, mode_.height, stride_, i};
  }
  return Status::error(ErrorCode::busy, "fake projector: no free buffer until the pending flip completes");
}

Status FakeProjector::present(const BackBuffer& buffer) {
  if (lost_) return Status::error(ErrorCode::device_lost, "fake projector: device lost");
  if (buffer.index < 0 || buffer.index >= static_cast<int>(buffers_.size())) {
    return Status::error(ErrorCode::invalid_argument, "fake projector: buffer index %d is not one of ours",
                         buffer.index);
  }
  if (queued_ >= 0) return Status::error(ErrorCode::busy, "fake projector: a flip is already pending");
  queued_ = buffer.index;
  ++presents_;
  return Status::ok();
}

Status FakeProjector::wait_vblank(MonoNs deadline_ns) {
  if (lost_) return Status::error(ErrorCode::device_lost, "fake projector: device lost");
  const auto period = static_cast<MonoNs>(1e9 / mode_.refresh_hz);
  if (paced_) {
    const MonoNs now = monotonic_now_ns();
    MonoNs next = last_vblank_ns_ == 0 ? now + period : last_vblank_ns_ + period;
    if (next < now) next = now;
    if (next > deadline_ns) return Status::error(ErrorCode::timeout, "fake projector: no vblank before the deadline");
    const timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    last_vblank_ns_ = next;
  } else {
    last_vblank_ns_ = std::max(last_vblank_ns_ + period, std::min(deadline_ns, monotonic_now_ns()));
  }
  if (queued_ >= 0) {
    front_ = queued_;
    queued_ = -1;
  }
  return Status::ok();
}

std::span<const std::byte> FakeProjector::front_pixels() const {
  if (front_ < 0) return {};
  const auto& b = buffers_[static_cast<std::size_t>(front_)];
  return {b.data(), b.size()};
}

}  // namespace fabmark::hal
