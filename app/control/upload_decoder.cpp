// SPDX-License-Identifier: MIT
#include "app/control/upload_decoder.hpp"

#include "app/image/image_io.hpp"

namespace fabmark::control {

Result<DecodedUpload> decode_upload(std::string_view bytes, const UploadLimits& limits) {
  if (bytes.size() > limits.max_bytes)
    return Status::error(ErrorCode::out_of_range, "the picture is %zu bytes; an upload may have at most %zu",
                         bytes.size(), limits.max_bytes);
  auto header = image::read_png_or_jpeg_header(bytes, "the upload");
  if (!header) return header.status();
  if (header->width > limits.max_side || header->height > limits.max_side)
    return Status::error(ErrorCode::out_of_range, "the picture is %dx%d pixels; at most %dx%d are taken", header->width,
                         header->height, limits.max_side, limits.max_side);
  auto decoded = image::decode_image(bytes, "the upload");
  if (!decoded) {
    // Whatever the decoder says, the file is no picture we can show.
    Status s = decoded.status();
    if (s.code() != ErrorCode::out_of_range) return Status::error(ErrorCode::parse_error, "%s", s.c_str());
    return s;
  }
  // The header is checked again against what was decoded (a JPEG may say one
  // size in a marker and decode to another).
  if (decoded->cols > limits.max_side || decoded->rows > limits.max_side)
    return Status::error(ErrorCode::out_of_range, "the picture decodes to %dx%d pixels; at most %dx%d are taken",
                         decoded->cols, decoded->rows, limits.max_side, limits.max_side);
  return DecodedUpload{std::move(*decoded), header->format[0] == 'P' ? "png" : "jpg"};
}

}  // namespace fabmark::control
