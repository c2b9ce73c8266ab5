// SPDX-License-Identifier: MIT
#include "drivers/v4l2/v4l2_format.hpp"

#include <linux/videodev2.h>
#include <strings.h>

namespace fabmark::drivers::v4l2 {

std::uint32_t fourcc_of(hal::PixelFormat format) noexcept {
  switch (format) {
    case hal::PixelFormat::grey: return V4L2_PIX_FMT_GREY;
    case hal::PixelFormat::y10: return V4L2_PIX_FMT_Y10;
    case hal::PixelFormat::y12: return V4L2_PIX_FMT_Y12;
    case hal::PixelFormat::y16: return V4L2_PIX_FMT_Y16;
    case hal::PixelFormat::yuyv: return V4L2_PIX_FMT_YUYV;
    case hal::PixelFormat::rgb24: return V4L2_PIX_FMT_RGB24;
    case hal::PixelFormat::bgr24: return V4L2_PIX_FMT_BGR24;
  }
  return 0;
}

std::optional<hal::PixelFormat> format_of_fourcc(std::uint32_t fourcc) noexcept {
  switch (fourcc) {
    case V4L2_PIX_FMT_GREY: return hal::PixelFormat::grey;
    case V4L2_PIX_FMT_Y10: return hal::PixelFormat::y10;
    case V4L2_PIX_FMT_Y12: return hal::PixelFormat::y12;
    case V4L2_PIX_FMT_Y16: return hal::PixelFormat::y16;
    case V4L2_PIX_FMT_YUYV: return hal::PixelFormat::yuyv;
    case V4L2_PIX_FMT_RGB24: return hal::PixelFormat::rgb24;
    case V4L2_PIX_FMT_BGR24: return hal::PixelFormat::bgr24;
    default: return std::nullopt;
  }
}

const char* fourcc_text(std::uint32_t fourcc, char (&out)[5]) noexcept {
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    out[i] = (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  out[4] = '\0';
  return out;
}

std::optional<hal::PixelFormat> parse_format(const char* name) noexcept {
  struct Name {
    const char* text;
    hal::PixelFormat format;
  };
  constexpr Name kNames[] = {{"GREY", hal::PixelFormat::grey}, {"Y10", hal::PixelFormat::y10},
                             {"Y12", hal::PixelFormat::y12},   {"Y16", hal::PixelFormat::y16},
                             {"YUYV", hal::PixelFormat::yuyv}, {"RGB3", hal::PixelFormat::rgb24},
                             {"BGR3", hal::PixelFormat::bgr24}};
  for (const auto& n : kNames) {
    if (strcasecmp(name, n.text) == 0) return n.format;
  }
  return std::nullopt;
}

}  // namespace fabmark::drivers::v4l2
