// SPDX-License-Identifier: MIT
// The textures the user chooses from: names, the producible range, and each
// pattern's defining structure.
#include "app/compensation/surface_texture.hpp"

#include <gtest/gtest.h>

#include <random>

namespace fabmark::compensation {
namespace {

constexpr Pattern kAll[] = {Pattern::rainbow, Pattern::brick,   Pattern::giraffe,
                            Pattern::cheetah, Pattern::checker, Pattern::uniform};

TEST(SurfaceTexture, NamesRoundTripAndUnknownOnesAreRefused) {
  for (const Pattern p : kAll) EXPECT_EQ(parse_pattern(to_string(p)), p);
  EXPECT_FALSE(parse_pattern("zebra").has_value());
  EXPECT_FALSE(parse_pattern("").has_value());
}

// What the projector can produce on the surface bounds every colour.
TEST(SurfaceTexture, EveryColourLiesInTheProducibleRange) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-150.f, 150.f);
  for (const Pattern p : kAll) {
    SurfaceTexture t;
    t.pattern = p;
    t.uniform_rgb[0] = 2.f;  // out of range on purpose: clamped
    t.uniform_rgb[2] = -1.f;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3f c = t.colour({u(rng), u(rng), u(rng)});
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_GE(c[ch], t.low) << to_string(p);
        EXPECT_LE(c[ch], t.high) << to_string(p);
      }
    }
  }
}

TEST(SurfaceTexture, CheckerAlternatesAcrossEachSquaresEdge) {
  SurfaceTexture t;
  t.pattern = Pattern::checker;
  t.scale_mm = 10;
  const Eigen::Vector3f a = t.colour({4.9f, 5, 5}), b = t.colour({5.1f + 5, 5, 5});
  EXPECT_NE(a, b);
  EXPECT_EQ(t.colour({4.9f, 5, 5}), t.colour({0.1f, 9.9f, 0.1f}));  // one square
  EXPECT_EQ(a, Eigen::Vector3f::Constant(t.low));
  EXPECT_EQ(b, Eigen::Vector3f::Constant(t.high));
}

TEST(SurfaceTexture, RainbowBandsRunOverTheFittedHeight) {
  SurfaceTexture t;
  t.fit_to(-40, 160);
  t.height_turns = 1;  // one whole hue turn from bottom to top: the same colour at both ends
  const Eigen::Vector3f bottom = t.colour({10, 0, -40}), top = t.colour({10, 0, 160}), middle = t.colour({10, 0, 60});
  EXPECT_LT((bottom - top).norm(), 1e-5f);
  EXPECT_GT((bottom - middle).norm(), 0.1f);
}

// Cheetah spots are spheres of radius 0.28 cells about one point per cell: they
// fill 4/3 pi 0.28^3 = 9.2 % of space (their overlaps are rare at that size), so of
// 20 000 random points 6-13 % must be dark (the binomial SD is 0.2 %).
TEST(SurfaceTexture, CheetahSpotsCoverTheirShareOfTheSurface) {
  SurfaceTexture t;
  t.pattern = Pattern::cheetah;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-200.f, 200.f);
  int dark = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) dark += t.colour({u(rng), u(rng), u(rng)}).x() < 0.2f ? 1 : 0;
  EXPECT_GT(dark, n * 6 / 100);
  EXPECT_LT(dark, n * 13 / 100);
}

TEST(SurfaceTexture, BrickMortarRunsAlongEveryCourse) {
  SurfaceTexture t;
  t.pattern = Pattern::brick;
  t.scale_mm = 8;
  // The bottom eighth of each 8 mm course is mortar (light, about equal channels);
  // the middle of a brick is red (R well above B).
  // (30, 8, 20.5): half a brick (8 mm of arc) from the vertical joint at y = 0.
  const Eigen::Vector3f mortar = t.colour({30, 0, 16.5f}), brick = t.colour({30, 8, 20.5f});
  EXPECT_LT(mortar.x() - mortar.z(), 0.1f);
  EXPECT_GT(brick.x() - brick.z(), 0.15f);
}

}  // namespace
}  // namespace fabmark::compensation
