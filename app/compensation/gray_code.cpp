// SPDX-License-Identifier: MIT
#include "app/compensation/gray_code.hpp"

#include <cmath>
#include <cstdint>

namespace fabmark::compensation {
namespace {

int bits_for(int n) noexcept {
  int bits = 0;
  while ((1 << bits) < n) ++bits;
  return bits;
}

// The channel mean: a grey pattern reaches the camera through every channel of V.
float grey(const cv::Mat& image, int x, int y) noexcept {
  if (image.type() == CV_8U) return image.at<std::uint8_t>(y, x);
  const auto& p = image.at<cv::Vec3b>(y, x);
  return (static_cast<float>(p[0]) + p[1] + p[2]) / 3.f;
}

}  // namespace

GrayCodeLayout GrayCodeLayout::for_projector(int width, int height) noexcept {
  return {width, height, bits_for(width), bits_for(height)};
}

Status render_gray_code_pattern(const GrayCodeLayout& layout, int index, cv::Mat& out) {
  if (layout.projector_width <= 0 || layout.projector_height <= 0) {
    return Status::error(ErrorCode::invalid_argument, "gray code: projector size %dx%d", layout.projector_width,
                         layout.projector_height);
  }
  if (index < 0 || index >= layout.pattern_count()) {
    return Status::error(ErrorCode::out_of_range, "gray code: pattern %d of %d", index, layout.pattern_count());
  }
  const int bit = index / 2;
  const bool inverse = (index % 2) == 1;
  const bool columns = bit < layout.column_bits;
  const int shift = columns ? layout.column_bits - 1 - bit : layout.row_bits - 1 - (bit - layout.column_bits);
  out.create(layout.projector_height, layout.projector_width, CV_8U);
  for (int y = 0; y < out.rows; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      const unsigned v = static_cast<unsigned>(columns ? x : y);
      const bool on = (((v ^ (v >> 1)) >> shift) & 1u) != 0;
      row[x] = (on != inverse) ? 255 : 0;
    }
  }
  return Status::ok();
}

Result<PixelMap> decode_gray_code(const GrayCodeLayout& layout, std::span<const cv::Mat> captures,
                                  const GrayCodeDecodeOptions& options) {
  if (static_cast<int>(captures.size()) != layout.pattern_count()) {
    return Status::error(ErrorCode::invalid_argument, "gray code: %zu captures but the layout has %d patterns",
                         captures.size(), layout.pattern_count());
  }
  const int w = captures[0].cols, h = captures[0].rows;
  for (std::size_t i = 0; i < captures.size(); ++i) {
    const auto& c = captures[i];
    if (c.cols != w || c.rows != h || (c.type() != CV_8UC3 && c.type() != CV_8U)) {
      return Status::error(ErrorCode::invalid_argument,
                           "gray code: capture %zu is %dx%d type %d; expected %dx%d CV_8UC3 or CV_8U", i, c.cols,
                           c.rows, c.type(), w, h);
    }
  }
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<std::uint32_t> column(n, 0), row(n, 0);
  std::vector<std::uint8_t> valid(n, 1);
  const auto threshold = static_cast<float>(options.min_contrast);
  for (int bit = 0; bit < layout.column_bits + layout.row_bits; ++bit) {
    const cv::Mat& on = captures[static_cast<std::size_t>(2 * bit)];
    const cv::Mat& off = captures[static_cast<std::size_t>(2 * bit + 1)];
    auto& code = bit < layout.column_bits ? column : row;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
        const float diff = grey(on, x, y) - grey(off, x, y);
        if (std::fabs(diff) < threshold) valid[i] = 0;
        code[i] = (code[i] << 1) | (diff > 0 ? 1u : 0u);
      }
    }
  }
  PixelMap map;
  map.camera_width = w;
  map.camera_height = h;
  map.projector_width = layout.projector_width;
  map.projector_height = layout.projector_height;
  map.projector_of_camera.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (valid[i] == 0) continue;
    // Gray to binary: each bit is the XOR of all the Gray bits above it.
    std::uint32_t xs = column[i], ys = row[i];
    for (std::uint32_t s = 1; s < 32; s <<= 1) {
      xs ^= xs >> s;
      ys ^= ys >> s;
    }
    if (xs >= static_cast<std::uint32_t>(layout.projector_width) ||
        ys >= static_cast<std::uint32_t>(layout.projector_height))
      continue;
    map.projector_of_camera[i] = static_cast<std::int32_t>(ys) * layout.projector_width + static_cast<std::int32_t>(xs);
  }
  build_inverse(map);
  return map;
}

}  // namespace fabmark::compensation
