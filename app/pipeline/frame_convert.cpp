// SPDX-License-Identifier: MIT
#include "app/pipeline/frame_convert.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace fabmark::pipeline {
namespace {

const char* name_of(hal::PixelFormat f) {
  switch (f) {
    case hal::PixelFormat::grey: return "GREY";
    case hal::PixelFormat::y10: return "Y10";
    case hal::PixelFormat::y12: return "Y12";
    case hal::PixelFormat::y16: return "Y16";
    case hal::PixelFormat::yuyv: return "YUYV";
    case hal::PixelFormat::rgb24: return "RGB3";
    case hal::PixelFormat::bgr24: return "BGR3";
  }
  return "?";
}

// Luma from R, G, B with BT.601 weights in 8.8 fixed point (77 + 150 + 29 = 256).
inline std::uint8_t luma(unsigned r, unsigned g, unsigned b) {
  return static_cast<std::uint8_t>((77 * r + 150 * g + 29 * b + 128) >> 8);
}

inline std::uint8_t clamp8(int v) { return static_cast<std::uint8_t>(std::clamp(v, 0, 255)); }

// Full-range BT.601 YUV to RGB (what UVC webcams send), 8.8 fixed point:
// R = Y + 1.402 V', G = Y - 0.344 U' - 0.714 V', B = Y + 1.772 U'.
inline void yuv_to_rgb(int y, int u, int v, std::uint8_t* rgb) {
  const int du = u - 128, dv = v - 128;
  rgb[0] = clamp8(y + ((359 * dv + 128) >> 8));
  rgb[1] = clamp8(y - ((88 * du + 183 * dv + 128) >> 8));
  rgb[2] = clamp8(y + ((454 * du + 128) >> 8));
}

}  // namespace

Status rgb_format_supported(hal::PixelFormat format, const char* camera) {
  switch (format) {
    case hal::PixelFormat::rgb24:
    case hal::PixelFormat::bgr24:
    case hal::PixelFormat::yuyv: return Status::ok();
    default:
      return Status::error(ErrorCode::unsupported,
                           "%s: format %s has no colour: the closed loop needs RGB3, BGR3 or YUYV from the RGB camera",
                           camera, name_of(format));
  }
}

cv::Mat to_grey8(const hal::FrameView& f, cv::Mat& scratch) {
  void* data = const_cast<std::byte*>(f.pixels.data());  // read-only use; cv::Mat has no const view
  const auto stride = static_cast<std::size_t>(f.stride);
  switch (f.format) {
    case hal::PixelFormat::grey: return {f.height, f.width, CV_8UC1, data, stride};
    case hal::PixelFormat::y10:
    case hal::PixelFormat::y12:
    case hal::PixelFormat::y16: {
      // Y10 and Y12 hold 0..1023 and 0..4095 in the low bits of a 16-bit word.
      const double full = f.format == hal::PixelFormat::y10   ? 1023.0
                          : f.format == hal::PixelFormat::y12 ? 4095.0
                                                              : 65535.0;
      const cv::Mat wide(f.height, f.width, CV_16UC1, data, stride);
      wide.convertTo(scratch, CV_8UC1, 255.0 / full);
      return scratch;
    }
    case hal::PixelFormat::yuyv:
      for (int y = 0; y < f.height; ++y) {
        const auto* in = reinterpret_cast<const std::uint8_t*>(f.line(y));
        auto* out = scratch.ptr<std::uint8_t>(y);
        for (int x = 0; x < f.width; ++x) out[x] = in[2 * x];  // Y0 U Y1 V: luma on even bytes
      }
      return scratch;
    case hal::PixelFormat::rgb24:
    case hal::PixelFormat::bgr24: {
      const bool rgb = f.format == hal::PixelFormat::rgb24;
      for (int y = 0; y < f.height; ++y) {
        const auto* in = reinterpret_cast<const std::uint8_t*>(f.line(y));
        auto* out = scratch.ptr<std::uint8_t>(y);
        for (int x = 0; x < f.width; ++x, in += 3) out[x] = rgb ? luma(in[0], in[1], in[2]) : luma(in[2], in[1], in[0]);
      }
      return scratch;
    }
  }
  return scratch;
}

bool to_rgb8(const hal::FrameView& f, cv::Mat& out) {
  switch (f.format) {
    case hal::PixelFormat::rgb24:
      for (int y = 0; y < f.height; ++y)
        std::memcpy(out.ptr<std::uint8_t>(y), f.line(y), static_cast<std::size_t>(f.width) * 3);
      return true;
    case hal::PixelFormat::bgr24:
      for (int y = 0; y < f.height; ++y) {
        const auto* in = reinterpret_cast<const std::uint8_t*>(f.line(y));
        auto* o = out.ptr<std::uint8_t>(y);
        for (int x = 0; x < f.width; ++x, in += 3, o += 3) o[0] = in[2], o[1] = in[1], o[2] = in[0];
      }
      return true;
    case hal::PixelFormat::yuyv:
      for (int y = 0; y < f.height; ++y) {
        const auto* in = reinterpret_cast<const std::uint8_t*>(f.line(y));
        auto* o = out.ptr<std::uint8_t>(y);
        for (int x = 0; x + 1 < f.width; x += 2, in += 4, o += 6) {
          yuv_to_rgb(in[0], in[1], in[3], o);
          yuv_to_rgb(in[2], in[1], in[3], o + 3);
        }
      }
      return true;
    default: return false;
  }
}

}  // namespace fabmark::pipeline
