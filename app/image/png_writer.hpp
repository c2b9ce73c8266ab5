// SPDX-License-Identifier: MIT
// PNG encoder for 8- and 16-bit images (stb_image_write only writes 8-bit): the
// chunks (IHDR, IDAT, IEND) and their CRCs are written here, the deflate stream by
// stb's zlib compressor. Samples are in file order (RGB/RGBA), continuous.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "platform/status.hpp"

namespace fabmark::image {

Result<std::string> encode_png(const cv::Mat& file_order_image);
std::uint32_t crc32(const unsigned char* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace fabmark::image
