// SPDX-License-Identifier: MIT
// fabmarkd's scan-out copy as a PPM: the header, the channel order out of
// XRGB8888 (B, G, R, X in memory) and the line padding of a dumb buffer's pitch.
#include "app/cli/scanout_copy.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstddef>

namespace fabmark::cli {
namespace {

TEST(ScanoutPpm, IsRgbInScanOrderWithoutThePitchPadding) {
  // 2x2 pixels, 12 bytes a line (4 of them padding, which must not leak).
  std::array<std::byte, 24> xrgb{};
  auto put = [&](int x, int y, int r, int g, int b) {
    std::byte* p = xrgb.data() + y * 12 + x * 4;
    p[0] = std::byte(b), p[1] = std::byte(g), p[2] = std::byte(r), p[3] = std::byte{0xee};
  };
  put(0, 0, 1, 2, 3);
  put(1, 0, 4, 5, 6);
  put(0, 1, 7, 8, 9);
  put(1, 1, 250, 251, 252);
  for (int y = 0; y < 2; ++y)
    for (int i = 8; i < 12; ++i) xrgb[y * 12 + i] = std::byte{0x77};
  drivers::drm::DrmProjector::ScanoutCopy copy{xrgb.data(), 2, 2, 12};
  const std::string ppm = scanout_ppm(copy);
  const std::string expected = std::string("P6\n2 2\n255\n") + "\x01\x02\x03\x04\x05\x06\x07\x08\x09\xfa\xfb\xfc";
  EXPECT_EQ(ppm, expected);
}

}  // namespace
}  // namespace fabmark::cli
