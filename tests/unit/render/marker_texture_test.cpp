// SPDX-License-Identifier: MIT
// MarkerTexture::flat_reach, on which the renderer's single-sample shading rests:
// within the reach it gives, the texture reads what it reads at the centre.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "app/markers/marker_geometry.hpp"
#include "app/markers/printed_marker.hpp"

namespace fabmark::markers {
namespace {

// Random centres over the texture square and random points within the reach
// returned for each: every such point samples within 2 kFlatTolerance of the
// centre (the bound flat_reach promises: both lie in one run of paper or of ink
// texels, each within kFlatTolerance of that run's value).
void expect_flat_within_reach(const MarkerTexture& texture, int* flat_centres) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-MarkerTexture::kExtent, MarkerTexture::kExtent);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  *flat_centres = 0;
  for (int k = 0; k < 20000; ++k) {
    const double a = coordinate(rng), b = coordinate(rng);
    const float reach = texture.flat_reach(a, b);
    ASSERT_GE(reach, 0.f);
    if (reach == 0.f) continue;
    ++*flat_centres;
    const float centre = texture.sample(a, b);
    for (int j = 0; j < 8; ++j) {
      const double r = reach * std::sqrt(unit(rng)), phi = 2 * M_PI * unit(rng);
      const float there = texture.sample(a + r * std::cos(phi), b + r * std::sin(phi));
      ASSERT_LE(std::abs(there - centre), 2 * MarkerTexture::kFlatTolerance)
          << "at (" << a << ", " << b << ") reach " << reach << " offset " << r;
    }
  }
}

TEST(MarkerTexture, SamplesWithinTheFlatReachReadTheCentresValue) {
  int flat = 0;
  const MarkerTexture sharp(kNaiveMarkerReflectance, 0.0);
  expect_flat_within_reach(sharp, &flat);
  // Most of the square is plain paper or solid ink; edges are a few texels wide.
  EXPECT_GT(flat, 10000);
  const MarkerTexture smoothed(kNaiveMarkerReflectance, kDefaultSmoothingSigmaS);
  expect_flat_within_reach(smoothed, &flat);
  EXPECT_GT(flat, 1000);  // the blur leaves the paper around the marker flat
}

TEST(MarkerTexture, NoReachOnAnEdgeOrOutsideTheSquare) {
  const MarkerTexture sharp(kNaiveMarkerReflectance, 0.0);
  // Along a line through the centre, wherever the value changes between two
  // neighbouring samples a texel apart, neither has any reach.
  const double step = 2 * MarkerTexture::kExtent / MarkerTexture::kResolution;
  int edges = 0;
  for (double a = -MarkerTexture::kExtent + step; a + step < MarkerTexture::kExtent; a += step) {
    if (std::abs(sharp.sample(a, 0.013) - sharp.sample(a + step, 0.013)) > 2 * MarkerTexture::kFlatTolerance) {
      ++edges;
      EXPECT_EQ(sharp.flat_reach(a, 0.013), 0.f) << a;
      EXPECT_EQ(sharp.flat_reach(a + step, 0.013), 0.f) << a;
    }
  }
  EXPECT_GE(edges, 4);  // a ring has at least two edges each side of its centre
  EXPECT_EQ(sharp.flat_reach(MarkerTexture::kExtent + 0.1, 0.0), 0.f);
  EXPECT_EQ(sharp.flat_reach(0.0, -MarkerTexture::kExtent - 0.1), 0.f);
}

}  // namespace
}  // namespace fabmark::markers
