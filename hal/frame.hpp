// SPDX-License-Identifier: MIT
// Frames and camera modes: what a camera driver hands the pipeline. A FrameView is
// a view into a driver-owned buffer (a V4L2 mmap slot, a simulator slot), never an
// owner: the pipeline reads it and gives the slot back with Camera::release().
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "platform/clock.hpp"

namespace fabmark::hal {

// The kernel's names (V4L2 fourcc) for the formats fabmark reads.
enum class PixelFormat : std::uint8_t {
  grey,   // V4L2_PIX_FMT_GREY: 8-bit luminance
  y10,    // V4L2_PIX_FMT_Y10: 10-bit luminance in 16-bit little-endian words
  y12,    // V4L2_PIX_FMT_Y12: 12-bit luminance in 16-bit little-endian words
  y16,    // V4L2_PIX_FMT_Y16: 16-bit luminance, little endian
  yuyv,   // V4L2_PIX_FMT_YUYV: 4:2:2 packed
  rgb24,  // V4L2_PIX_FMT_RGB24: 8-bit R, G, B
  bgr24,  // V4L2_PIX_FMT_BGR24: 8-bit B, G, R (OpenCV's order)
};

constexpr int bytes_per_pixel(PixelFormat f) noexcept {
  switch (f) {
    case PixelFormat::grey: return 1;
    case PixelFormat::y10:
    case PixelFormat::y12:
    case PixelFormat::y16:
    case PixelFormat::yuyv: return 2;
    case PixelFormat::rgb24:
    case PixelFormat::bgr24: return 3;
  }
  return 0;
}

// The format's V4L2 fourcc as text ("GREY", "RGB3"), for messages and files.
constexpr const char* fourcc_name(PixelFormat f) noexcept {
  switch (f) {
    case PixelFormat::grey: return "GREY";
    case PixelFormat::y10: return "Y10";
    case PixelFormat::y12: return "Y12";
    case PixelFormat::y16: return "Y16";
    case PixelFormat::yuyv: return "YUYV";
    case PixelFormat::rgb24: return "RGB3";
    case PixelFormat::bgr24: return "BGR3";
  }
  return "?";
}

struct CameraMode {
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::grey;
  double frame_interval_s = 1.0 / 60.0;
};

struct FrameView {
  std::span<const std::byte> pixels;  // stride * height bytes
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes per line
  PixelFormat format = PixelFormat::grey;
  MonoNs exposure_start_ns = 0;  // CLOCK_MONOTONIC, start of exposure
  MonoNs exposure_ns = 0;        // its length, where the driver knows it; 0 = unknown
  std::uint32_t sequence = 0;    // driver frame counter; gaps mean dropped frames
  int slot = -1;                 // driver buffer index, handed back on release

  [[nodiscard]] bool valid() const noexcept { return slot >= 0 && !pixels.empty(); }
  [[nodiscard]] const std::byte* line(int y) const noexcept {
    return pixels.data() + static_cast<std::ptrdiff_t>(y) * stride;
  }
};

}  // namespace fabmark::hal
