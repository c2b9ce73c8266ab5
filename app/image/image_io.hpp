// SPDX-License-Identifier: MIT
// Image files in and out: PNG (8- and 16-bit; grey, grey+alpha, RGB, RGBA), JPEG
// (8-bit) through stb, and PGM/PPM (P5/P6, maxval up to 65535) written here.
// Images are cv::Mat in OpenCV's channel order (BGR, BGRA); 16-bit files give CV_16U.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <string_view>

#include "platform/status.hpp"

namespace fabmark::image {

// What a PNG or JPEG file's header says, without decoding it: to refuse an
// image by its size before its pixels are allocated. Anything else is refused.
struct ImageHeader {
  int width = 0, height = 0, channels = 0;
  const char* format = "";  // "PNG" or "JPEG"
};
Result<ImageHeader> read_png_or_jpeg_header(std::string_view bytes, std::string_view name);

// By content (magic bytes), whatever the extension.
Result<cv::Mat> read_image(const std::string& path);
Result<cv::Mat> decode_image(std::string_view bytes, std::string_view name);

// By extension: .png, .jpg/.jpeg, .pgm (1 channel), .ppm (3 channels). Atomic.
// JPEG is 8-bit only; `jpeg_quality` is 1..100.
Status write_image(const std::string& path, const cv::Mat& image, int jpeg_quality = 92);
Result<std::string> encode_image(const cv::Mat& image, std::string_view extension, int jpeg_quality = 92);

}  // namespace fabmark::image
