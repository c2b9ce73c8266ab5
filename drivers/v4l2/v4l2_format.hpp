// SPDX-License-Identifier: MIT
// HAL pixel formats and the V4L2 fourcc codes they stand for.
#pragma once

#include <cstdint>
#include <optional>

#include "hal/frame.hpp"

namespace fabmark::drivers::v4l2 {

std::uint32_t fourcc_of(hal::PixelFormat format) noexcept;
std::optional<hal::PixelFormat> format_of_fourcc(std::uint32_t fourcc) noexcept;
// "GREY", "Y10 ", ... for messages; `out` must hold 5 bytes.
const char* fourcc_text(std::uint32_t fourcc, char (&out)[5]) noexcept;
// Parses "GREY", "Y10", "Y16", "YUYV", "RGB3", "BGR3" (case-insensitive).
std::optional<hal::PixelFormat> parse_format(const char* name) noexcept;

}  // namespace fabmark::drivers::v4l2
