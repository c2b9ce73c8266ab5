// SPDX-License-Identifier: MIT
// A picture uploaded on the control page, checked before it costs anything: its
// bytes, then its header (PNG or JPEG only; the size it declares), and only then
// decoded, so the decoder's buffer is bounded by the limits, never by the header.
#pragma once

#include <opencv2/core.hpp>
#include <string_view>

#include "platform/status.hpp"

namespace fabmark::control {

struct UploadLimits {
  std::size_t max_bytes = std::size_t{16} << 20;
  int max_side = 4096;  // the texture library's mip pyramid takes at most this
};

struct DecodedUpload {
  cv::Mat image;
  const char* extension = "";  // "png" or "jpg": what the bytes are
};

// Refusals: out_of_range (too many bytes or pixels: HTTP 413), unsupported or
// parse_error (not a PNG or JPEG, or one that does not decode: 415).
Result<DecodedUpload> decode_upload(std::string_view bytes, const UploadLimits& limits);

}  // namespace fabmark::control
