// SPDX-License-Identifier: MIT
#include "app/sim/frame_slots.hpp"

#include <algorithm>

namespace fabmark::sim {

FrameSlots::FrameSlots(int count, int rows, int cols, int type) {
  for (int i = 0; i < count; ++i) images_.emplace_back(rows, cols, type);
  held_.assign(images_.size(), false);
}

Result<std::size_t> FrameSlots::free_slot(const char* device) const {
  const auto free = std::find(held_.begin(), held_.end(), false);
  if (free == held_.end())
    return Status::error(ErrorCode::busy, "%s: all %zu slots held; release() frames", device, held_.size());
  return static_cast<std::size_t>(free - held_.begin());
}

hal::FrameView FrameSlots::hand_out(std::size_t slot, hal::PixelFormat format, MonoNs exposure_start_ns,
                                    std::uint32_t sequence) noexcept {
  held_[slot] = true;
  const cv::Mat& m = images_[slot];
  hal::FrameView f;
  f.pixels = std::span<const std::byte>(reinterpret_cast<const std::byte*>(m.data),
                                        m.step[0] * static_cast<std::size_t>(m.rows));
  f.width = m.cols;
  f.height = m.rows;
  f.stride = static_cast<int>(m.step[0]);
  f.format = format;
  f.exposure_start_ns = exposure_start_ns;
  f.sequence = sequence;
  f.slot = static_cast<int>(slot);
  return f;
}

void FrameSlots::release(const hal::FrameView& frame) noexcept {
  if (frame.slot >= 0 && static_cast<std::size_t>(frame.slot) < held_.size())
    held_[static_cast<std::size_t>(frame.slot)] = false;
}

}  // namespace fabmark::sim
