// SPDX-License-Identifier: MIT
// Gray-code structured light between the projector and the coaxial RGB camera:
// the patterns to project (columns then rows, most significant bit first, each
// followed by its inverse) and their decoding into a per-camera-pixel projector
// pixel. A pattern and its inverse make the bit decision a sign test that needs no
// global threshold, and their difference is the contrast that tells a lit, in-focus
// pixel from one the projector does not reach.
#pragma once

#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "app/compensation/pixel_map.hpp"
#include "platform/status.hpp"

namespace fabmark::compensation {

struct GrayCodeLayout {
  int projector_width = 0;
  int projector_height = 0;
  int column_bits = 0;  // ceil(log2(width))
  int row_bits = 0;     // ceil(log2(height))

  static GrayCodeLayout for_projector(int width, int height) noexcept;
  // Pattern/inverse pairs: 2 * (column_bits + row_bits) images.
  [[nodiscard]] int pattern_count() const noexcept { return 2 * (column_bits + row_bits); }
};

// Pattern `index` (0 .. pattern_count - 1): pairs (2k, 2k+1) are bit k and its
// inverse; k < column_bits encodes columns, the rest rows. CV_8U, 0 or 255.
Status render_gray_code_pattern(const GrayCodeLayout& layout, int index, cv::Mat& out);

struct GrayCodeDecodeOptions {
  // A camera pixel is valid only if every pattern/inverse pair differs by at least
  // this many grey levels (0-255): below it the bit is noise, the pixel is in
  // shadow, off the projector, or on a stripe edge blurred by the projector's PSF.
  double min_contrast = 12.0;
};

// `captures[i]` is the RGB camera's image (CV_8UC3 or CV_8U, all the same size) of
// pattern i. The grey level is the channel mean, so colour mixing does not matter.
Result<PixelMap> decode_gray_code(const GrayCodeLayout& layout, std::span<const cv::Mat> captures,
                                  const GrayCodeDecodeOptions& options);

}  // namespace fabmark::compensation
