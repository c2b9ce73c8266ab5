// SPDX-License-Identifier: MIT
#include "app/compensation/mip_pyramid.hpp"

#include <algorithm>
#include <cmath>

namespace fabmark::compensation {
namespace {

// One channel of an 8- or 16-bit pixel as a byte (16-bit: the high byte, rounded).
std::uint8_t byte_of(const cv::Mat& m, int x, int y, int channel) noexcept {
  if (m.depth() == CV_16U) {
    const unsigned v = m.ptr<std::uint16_t>(y)[x * m.channels() + channel];
    return static_cast<std::uint8_t>((v + 128u) / 257u);
  }
  return m.ptr<std::uint8_t>(y)[x * m.channels() + channel];
}

}  // namespace

Result<MipPyramid> MipPyramid::build(const cv::Mat& image, const char* name) {
  if (image.empty()) return Status::error(ErrorCode::invalid_argument, "%s: the image is empty", name);
  if (image.depth() != CV_8U && image.depth() != CV_16U)
    return Status::error(ErrorCode::unsupported, "%s: only 8- and 16-bit images are textures", name);
  const int ch = image.channels();
  if (ch != 1 && ch != 3 && ch != 4)
    return Status::error(ErrorCode::unsupported, "%s: %d channels; expected grey, RGB or RGBA", name, ch);
  if (image.cols > kMaxSide || image.rows > kMaxSide)
    return Status::error(ErrorCode::out_of_range,
                         "%s: %dx%d is larger than the %d px a side a texture may have (the camera resolves no more "
                         "on the object); scale it down",
                         name, image.cols, image.rows, kMaxSide);
  MipPyramid p;
  int w = image.cols, h = image.rows;
  std::size_t total = 0;
  for (;;) {
    const auto l = static_cast<std::size_t>(p.levels_);
    p.size_[l] = {w, h};
    p.offset_[l] = total;
    total += static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3;
    ++p.levels_;
    if ((w == 1 && h == 1) || p.levels_ == kMaxLevels) break;
    w = std::max(1, w / 2);
    h = std::max(1, h / 2);
  }
  p.texels_.resize(total);
  // Level 0: RGB bytes (the target is RGB; OpenCV's images are BGR).
  for (int y = 0; y < image.rows; ++y) {
    std::uint8_t* out = p.texels_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(image.cols) * 3;
    for (int x = 0; x < image.cols; ++x) {
      if (ch == 1) {
        out[3 * x] = out[3 * x + 1] = out[3 * x + 2] = byte_of(image, x, y, 0);
      } else {
        out[3 * x] = byte_of(image, x, y, 2);
        out[3 * x + 1] = byte_of(image, x, y, 1);
        out[3 * x + 2] = byte_of(image, x, y, 0);
      }
    }
  }
  // Each level the rounded mean of 2 x 2 texels of the one before. An odd side
  // drops its last row or column (clamped reads would weight it twice instead);
  // that is at most one texel in a level's width, as OpenGL's floor convention.
  for (int l = 1; l < p.levels_; ++l) {
    const auto src = static_cast<std::size_t>(l - 1), dst = static_cast<std::size_t>(l);
    const int sw = p.size_[src][0], sh = p.size_[src][1], dw = p.size_[dst][0], dh = p.size_[dst][1];
    const std::uint8_t* s = p.texels_.data() + p.offset_[src];
    std::uint8_t* d = p.texels_.data() + p.offset_[dst];
    for (int y = 0; y < dh; ++y) {
      const int y0 = std::min(2 * y, sh - 1), y1 = std::min(2 * y + 1, sh - 1);
      for (int x = 0; x < dw; ++x) {
        const int x0 = std::min(2 * x, sw - 1), x1 = std::min(2 * x + 1, sw - 1);
        for (int c = 0; c < 3; ++c) {
          const auto at = [&](int xx, int yy) {
            return static_cast<unsigned>(
                s[(static_cast<std::size_t>(yy) * static_cast<std::size_t>(sw) + static_cast<std::size_t>(xx)) * 3 +
                  static_cast<std::size_t>(c)]);
          };
          const unsigned sum = at(x0, y0) + at(x1, y0) + at(x0, y1) + at(x1, y1);
          d[(static_cast<std::size_t>(y) * static_cast<std::size_t>(dw) + static_cast<std::size_t>(x)) * 3 +
            static_cast<std::size_t>(c)] = static_cast<std::uint8_t>((sum + 2u) / 4u);
        }
      }
    }
  }
  return p;
}

Eigen::Vector3f MipPyramid::texel(int level, int x, int y) const noexcept {
  const auto l = static_cast<std::size_t>(level);
  const std::uint8_t* t =
      texels_.data() + offset_[l] +
      (static_cast<std::size_t>(y) * static_cast<std::size_t>(size_[l][0]) + static_cast<std::size_t>(x)) * 3;
  constexpr float k = 1.f / 255.f;
  return {t[0] * k, t[1] * k, t[2] * k};
}

Eigen::Vector3f MipPyramid::bilinear(int level, const Eigen::Vector2f& uv) const noexcept {
  level = std::clamp(level, 0, levels_ - 1);
  const int w = width(level), h = height(level);
  // Texel centres at (i + 0.5) / w; v runs up the image, rows down it. The
  // fractional part first keeps the float products small for any uv.
  const float u = uv.x() - std::floor(uv.x()), v = uv.y() - std::floor(uv.y());
  const float fx = u * static_cast<float>(w) - 0.5f, fy = (1.f - v) * static_cast<float>(h) - 0.5f;
  const float bx = std::floor(fx), by = std::floor(fy);
  const float ax = fx - bx, ay = fy - by;
  // Neighbours clamped at the image's edges, not wrapped: a picture's opposite
  // edge must not bleed in (the cone's apex, v = 1, would take the bottom row).
  const int x0 = std::clamp(static_cast<int>(bx), 0, w - 1), y0 = std::clamp(static_cast<int>(by), 0, h - 1);
  const int x1 = std::min(static_cast<int>(bx) + 1, w - 1), y1 = std::min(static_cast<int>(by) + 1, h - 1);
  return (1 - ay) * ((1 - ax) * texel(level, x0, y0) + ax * texel(level, x1, y0)) +
         ay * ((1 - ax) * texel(level, x0, y1) + ax * texel(level, x1, y1));
}

Eigen::Vector3f MipPyramid::sample(const Eigen::Vector2f& uv, float lod) const noexcept {
  if (!(lod > 0)) return bilinear(0, uv);  // magnified (or NaN): level 0
  const float top = static_cast<float>(levels_ - 1);
  if (lod >= top) return bilinear(levels_ - 1, uv);
  const float base = std::floor(lod);
  const float t = lod - base;
  const int l = static_cast<int>(base);
  return (1 - t) * bilinear(l, uv) + t * bilinear(l + 1, uv);
}

}  // namespace fabmark::compensation
