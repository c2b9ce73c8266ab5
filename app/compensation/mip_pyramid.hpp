// SPDX-License-Identifier: MIT
// An image texture as the compensation samples it: the picture in RGB bytes and
// its mip levels (each half the size of the one before, a 2 x 2 box filter),
// built once when the image is loaded and never changed afterwards, so the frame
// path reads it from any thread without a lock. Sampling is bilinear within a
// level and linear between the two levels around the pixel's level of detail
// (trilinear), as Williams' "Pyramidal parametrics" (1983) and OpenGL do it: a
// texture minified on the object shows the mean colour of the texels a camera
// pixel covers, where point sampling of level 0 would alias.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "platform/status.hpp"

namespace fabmark::compensation {

class MipPyramid {
 public:
  // The largest side accepted: the RGB camera is 1280 x 960, so a texture of 4096
  // a side already has more texels than the camera resolves on an object filling
  // its view; the pyramid of a 4096 x 4096 image is 64 MiB (RGB bytes, 4/3 for the
  // levels), and a TextureLibrary's 8 slots stay within 512 MiB of the appliance's memory.
  static constexpr int kMaxSide = 4096;
  static constexpr int kMaxLevels = 13;  // 4096 -> 1

  // From an 8- or 16-bit image with 1, 3 or 4 channels in OpenCV's order (grey,
  // BGR, BGRA; alpha is ignored: the object is opaque). `name` is for messages.
  static Result<MipPyramid> build(const cv::Mat& image, const char* name);

  [[nodiscard]] int levels() const noexcept { return levels_; }
  [[nodiscard]] int width(int level) const noexcept { return size_[static_cast<std::size_t>(level)][0]; }
  [[nodiscard]] int height(int level) const noexcept { return size_[static_cast<std::size_t>(level)][1]; }
  [[nodiscard]] std::size_t bytes() const noexcept { return texels_.size(); }
  // One texel of one level, RGB in [0, 1].
  [[nodiscard]] Eigen::Vector3f texel(int level, int x, int y) const noexcept;

  // Bilinear within `level` at texture coordinates uv (OBJ convention: u right, v
  // up, [0, 1] over the image; outside it the image repeats, as OBJ viewers do,
  // but no texel is blended with the opposite edge's: a picture does not bleed).
  [[nodiscard]] Eigen::Vector3f bilinear(int level, const Eigen::Vector2f& uv) const noexcept;
  // Trilinear: `lod` is log2 of a camera pixel's footprint in level-0 texels
  // (clamped to [0, levels - 1]; below 0 is magnification, bilinear of level 0).
  [[nodiscard]] Eigen::Vector3f sample(const Eigen::Vector2f& uv, float lod) const noexcept;

 private:
  MipPyramid() = default;
  int levels_ = 0;
  std::array<std::array<int, 2>, kMaxLevels> size_{};
  std::array<std::size_t, kMaxLevels> offset_{};  // first byte of each level in texels_
  std::vector<std::uint8_t> texels_;              // RGB, row-major, level after level
};

}  // namespace fabmark::compensation
