// SPDX-License-Identifier: MIT
// The buffers a simulated camera renders into, standing in for a driver's mapped
// buffers: allocated once at construction; a frame handed out holds its slot until
// the consumer releases it, and with every slot held the camera reports busy, as
// a V4L2 queue with no buffer to dequeue into would. No allocation after set-up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "hal/frame.hpp"
#include "platform/status.hpp"

namespace fabmark::sim {

class FrameSlots {
 public:
  FrameSlots() = default;
  // `count` images of rows x cols of OpenCV type `type`.
  FrameSlots(int count, int rows, int cols, int type);

  // A slot no frame holds, or a busy error naming `device`. The slot stays free
  // until hand_out(), so a render that fails leaves nothing held.
  [[nodiscard]] Result<std::size_t> free_slot(const char* device) const;
  [[nodiscard]] cv::Mat& image(std::size_t slot) noexcept { return images_[slot]; }
  // Marks the slot held and returns the view of its image.
  hal::FrameView hand_out(std::size_t slot, hal::PixelFormat format, MonoNs exposure_start_ns,
                          std::uint32_t sequence) noexcept;
  // Frees the frame's slot; a frame that is not one of ours is ignored.
  void release(const hal::FrameView& frame) noexcept;

 private:
  std::vector<cv::Mat> images_;
  std::vector<bool> held_;
};

}  // namespace fabmark::sim
