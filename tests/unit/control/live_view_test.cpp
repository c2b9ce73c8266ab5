// SPDX-License-Identifier: MIT
#include "app/pipeline/live_view.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <memory>
#include <vector>

namespace fabmark::pipeline {
namespace {

constexpr MonoNs kMs = 1'000'000;

TEST(LiveView, TheIrThumbnailPointSamplesTheFrameAtEachCellsCentre) {
  // 512 x 300 grey: the step is 2 (512 / 256), the thumbnail 256 x 150, pixel
  // (x, y) the frame's (2x + 1, 2y + 1).
  constexpr int w = 512, h = 300, stride = 520;
  std::vector<std::byte> pixels(static_cast<std::size_t>(stride) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) pixels[static_cast<std::size_t>(y * stride + x)] = std::byte((x + 3 * y) & 255);
  hal::FrameView f;
  f.pixels = pixels;
  f.width = w;
  f.height = h;
  f.stride = stride;
  f.slot = 0;
  LiveView view(0.25);
  auto t = std::make_unique<Thumbnail>();
  EXPECT_FALSE(view.ir(*t));
  view.offer_ir(f, 17, 1000 * kMs);
  ASSERT_TRUE(view.ir(*t));
  EXPECT_EQ(t->width, 256);
  EXPECT_EQ(t->height, 150);
  EXPECT_EQ(t->channels, 1);
  EXPECT_EQ(t->frame, 17u);
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{100, 7}, std::pair{255, 149}})
    EXPECT_EQ(t->pixels[static_cast<std::size_t>(y * 256 + x)], ((2 * x + 1) + 3 * (2 * y + 1)) & 255) << x << "," << y;
  // Within the period nothing new is copied; after it, the next frame is.
  view.offer_ir(f, 18, 1100 * kMs);
  ASSERT_TRUE(view.ir(*t));
  EXPECT_EQ(t->frame, 17u);
  view.offer_ir(f, 19, 1250 * kMs);
  ASSERT_TRUE(view.ir(*t));
  EXPECT_EQ(t->frame, 19u);
}

TEST(LiveView, TenBitIrFramesAreShownByTheirEightHighBits) {
  constexpr int w = 4, h = 2;
  std::vector<std::byte> pixels(static_cast<std::size_t>(w * h * 2));
  for (int i = 0; i < w * h; ++i) {
    const unsigned v = 1023u - 100u * static_cast<unsigned>(i);  // Y10: little-endian words
    pixels[static_cast<std::size_t>(2 * i)] = std::byte(v & 255);
    pixels[static_cast<std::size_t>(2 * i + 1)] = std::byte(v >> 8);
  }
  hal::FrameView f;
  f.pixels = pixels;
  f.width = w;
  f.height = h;
  f.stride = 2 * w;
  f.format = hal::PixelFormat::y10;
  f.slot = 0;
  LiveView view;
  view.offer_ir(f, 1, kMs);
  auto t = std::make_unique<Thumbnail>();
  ASSERT_TRUE(view.ir(*t));
  ASSERT_EQ(t->width, 4);
  for (int i = 0; i < w * h; ++i) EXPECT_EQ(t->pixels[static_cast<std::size_t>(i)], (1023 - 100 * i) >> 2);
}

TEST(LiveView, TheProjectorThumbnailIsTheScanOutBufferInRgbOrder) {
  // 640 x 360 XRGB8888 (B, G, R, X in memory): step 3, thumbnail 213 x 120.
  constexpr int w = 640, h = 360, stride = 4 * w;
  std::vector<std::byte> pixels(static_cast<std::size_t>(stride) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::byte* p = &pixels[static_cast<std::size_t>(y * stride + 4 * x)];
      p[0] = std::byte(x & 255);  // B
      p[1] = std::byte(y & 255);  // G
      p[2] = std::byte(200);      // R
      p[3] = std::byte(0);
    }
  hal::BackBuffer b;
  b.pixels = pixels;
  b.width = w;
  b.height = h;
  b.stride = stride;
  b.index = 0;
  LiveView view;
  view.offer_projector(b, 5, kMs);
  auto t = std::make_unique<Thumbnail>();
  ASSERT_TRUE(view.projector(*t));
  EXPECT_EQ(t->width, 213);
  EXPECT_EQ(t->height, 120);
  EXPECT_EQ(t->channels, 3);
  const std::size_t at = 3 * static_cast<std::size_t>(50 * 213 + 70);
  EXPECT_EQ(t->pixels[at + 0], 200);                 // R
  EXPECT_EQ(t->pixels[at + 1], (3 * 50 + 1) & 255);  // G: the row sampled
  EXPECT_EQ(t->pixels[at + 2], (3 * 70 + 1) & 255);  // B: the column sampled
}

TEST(LiveView, AFrameShorterThanItsLinesSayIsNotRead) {
  std::vector<std::byte> pixels(100);
  hal::FrameView f;
  f.pixels = pixels;
  f.width = 64;
  f.height = 64;
  f.stride = 64;
  f.slot = 0;
  LiveView view;
  view.offer_ir(f, 1, kMs);
  auto t = std::make_unique<Thumbnail>();
  EXPECT_FALSE(view.ir(*t));
}

}  // namespace
}  // namespace fabmark::pipeline

namespace fabmark::pipeline {
namespace {

// A tall, narrow frame: the step comes from the longer side (1000 / 256 -> 4), the
// same along both axes, so every sample lies inside the frame.
TEST(LiveView, ATallNarrowFrameIsSampledWithOneStepInsideIt) {
  constexpr int w = 30, h = 1000;
  std::vector<std::byte> pixels(static_cast<std::size_t>(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) pixels[static_cast<std::size_t>(y * w + x)] = std::byte((7 * x + y) & 255);
  hal::FrameView f;
  f.pixels = pixels;
  f.width = w;
  f.height = h;
  f.stride = w;
  f.slot = 0;
  LiveView view;
  view.offer_ir(f, 1, kMs);
  auto t = std::make_unique<Thumbnail>();
  ASSERT_TRUE(view.ir(*t));
  ASSERT_EQ(t->width, 7);
  ASSERT_EQ(t->height, 250);
  EXPECT_EQ(t->pixels[static_cast<std::size_t>(249 * 7 + 6)], (7 * (4 * 6 + 2) + (4 * 249 + 2)) & 255);
}

}  // namespace
}  // namespace fabmark::pipeline
