// SPDX-License-Identifier: MIT
// The step kernel's vector path against its single-lane reference: the same state,
// tile outputs and counts, bit for bit, on random pixels that hit every guard
// (no light predicted, light below one level, clipped captures, no surface, a
// surface change, P clamped at both ends), for every set of constants the
// compensator uses and for ranges that start and end inside a block.
#include "app/compensation/step_kernel.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace fabmark::compensation::kernel {
namespace {

struct Pixels {
  std::vector<ModelBlock> model;
  std::vector<StateBlock> state;
  Tile tile{};
};

Pixels random_pixels(std::mt19937& rng, std::size_t blocks) {
  Pixels px;
  px.model.resize(blocks);
  px.state.resize(blocks);
  std::uniform_int_distribution<int> byte(0, 255), coin(0, 9);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  // A V^-1 with cross-talk and V^-1 E: quantised as the compensator does (scale 30000 / 1.4).
  const float scale = 30000.f / 1.4f;
  for (auto& m : px.model) {
    for (int l = 0; l < kLanes; ++l) {
      for (int e = 0; e < 9; ++e) {
        const bool diagonal = e % 4 == 0;
        m.v_inv[e][l] =
            static_cast<std::int16_t>(std::lround((diagonal ? 1.f + 0.4f * unit(rng) : -0.2f * unit(rng)) * scale));
      }
      for (int c = 0; c < 3; ++c) {
        m.v_inv_e[c][l] = static_cast<std::int16_t>(std::lround(0.06f * unit(rng) * scale));
      }
      m.inv_distance[l] = 1.f / (1000.f + 100.f * unit(rng));
    }
  }
  for (auto& s : px.state) {
    for (int l = 0; l < kLanes; ++l) {
      const int kind = coin(rng);
      for (int c = 0; c < 3; ++c) {
        s.a[c][l] = static_cast<std::uint16_t>(100 + std::lround(unit(rng) * 16000.f));
        // Never lit, lit by nothing, below one level, or an ordinary prediction.
        s.radiance[c][l] = kind == 0   ? kNoRadiance
                           : kind == 1 ? std::uint16_t{0}
                           : kind == 2 ? static_cast<std::uint16_t>(byte(rng) % 16)
                                       : static_cast<std::uint16_t>(16 + std::lround(unit(rng) * 8000.f));
      }
      if (kind == 0) {
        for (int c = 0; c < 3; ++c) s.radiance[c][l] = kNoRadiance;
        s.key[l] = 0;
      } else {
        s.key[l] = static_cast<std::uint32_t>(1 + coin(rng) % 3);
      }
    }
  }
  Tile& t = px.tile;
  for (int i = 0; i < kTile; ++i) {
    // Byte 3 holds the next pixel's red in a real gather: random here, never read.
    t.capture[i] = static_cast<std::uint32_t>(byte(rng)) << 24;
    t.target[i] = static_cast<std::uint32_t>(byte(rng)) << 24;
    for (int c = 0; c < 3; ++c) {
      const int k = coin(rng);
      t.capture[i] |= static_cast<std::uint32_t>(k == 0 ? 255 : k == 1 ? 254 : byte(rng)) << (8 * c);
      t.target[i] |= static_cast<std::uint32_t>(k == 2 ? 0 : byte(rng)) << (8 * c);
    }
    const int d = coin(rng);
    t.distance[i] = d == 0   ? std::numeric_limits<float>::infinity()
                    : d == 1 ? 0.f
                    : d == 2 ? -1.f
                             : 400.f + 800.f * unit(rng);
    t.key[i] = static_cast<std::uint32_t>(coin(rng) % 4);  // 0: no surface
    t.cos_incidence[i] = coin(rng) == 0 ? 0.f : unit(rng);
    t.prior[i] = coin(rng) == 0 ? 0.f : 5.f * unit(rng);  // 0: A(0) at the lower bound; > 4: at the upper
  }
  return px;
}

bool same_bytes(const void* a, const void* b, std::size_t n) { return std::memcmp(a, b, n) == 0; }

TEST(StepKernel, VectorPathMatchesTheSingleLaneReferenceBitForBit) {
  std::mt19937 rng(7);
  const std::size_t blocks = kTile / kLanes + 2;
  int cases = 0;
  for (int variant = 0; variant < 32; ++variant) {
    StepConstants k;
    k.update = (variant & 1) != 0;
    k.reset_on_change = (variant & 2) != 0;
    k.proposed = (variant & 4) != 0;
    k.foreshortening = k.proposed && (variant & 8) != 0;
    k.prior = (variant & 16) != 0;
    k.a0 = 4096;
    k.a_min = 82;
    k.a_max = 16384;
    k.unscale = 1.4f / 30000.f;
    // Ranges that start inside a block, cover whole blocks, or are a few lanes.
    for (const auto& [first, count] :
         {std::pair<std::size_t, int>{0, kTile}, {3, kTile - 5}, {12, 200}, {5, 2}, {8, 1}, {1, 9}}) {
      const Pixels start = random_pixels(rng, blocks);
      Pixels reference = start;
      Counts cr;
      update_reflectance(k, reference.tile, reference.state.data(), first, count, Path::single_lane, cr);
      project(k, reference.tile, reference.model.data(), reference.state.data(), first, count, Path::single_lane, cr);
      for (const Path path : {Path::portable, Path::avx2})
        for (int fused = 0; fused < (k.reset_on_change ? 2 : 1); ++fused) {  // one pass: the step without an atlas
          if (!available(path)) continue;  // AVX2: compiled on x86-64, run where the CPU has it
          Pixels vector = start;
          Counts cv;
          if (fused != 0) {
            update_and_project(k, vector.tile, vector.model.data(), vector.state.data(), first, count, path, cv);
          } else {
            update_reflectance(k, vector.tile, vector.state.data(), first, count, path, cv);
            project(k, vector.tile, vector.model.data(), vector.state.data(), first, count, path, cv);
          }
          SCOPED_TRACE(::testing::Message() << "variant " << variant << ", first " << first << ", count " << count
                                            << ", path " << static_cast<int>(path) << ", fused " << fused);
          EXPECT_TRUE(same_bytes(reference.state.data(), vector.state.data(), blocks * sizeof(StateBlock)));
          EXPECT_TRUE(same_bytes(reference.tile.out, vector.tile.out, 4 * static_cast<std::size_t>(count)));
          // A after eq. (4) is defined where the pixel was lit before (the atlas reads it only there).
          for (int i = 0; i < count; ++i) {
            const std::size_t p = first + static_cast<std::size_t>(i);
            if (start.state[p / kLanes].radiance[0][p % kLanes] == kNoRadiance) continue;
            for (int c = 0; c < 3; ++c)
              EXPECT_TRUE(same_bytes(&reference.tile.a_updated[c][i], &vector.tile.a_updated[c][i], sizeof(float)));
          }
          EXPECT_EQ(cr.lit, cv.lit);
          EXPECT_EQ(cr.clamped, cv.clamped);
          EXPECT_EQ(cr.saturated, cv.saturated);
          EXPECT_EQ(cr.reset, cv.reset);
          // The state outside the range is untouched.
          for (std::size_t p = 0; p < blocks * kLanes; ++p) {
            if (p >= first && p < first + static_cast<std::size_t>(count)) continue;
            const auto& a = start.state[p / kLanes];
            const auto& b = vector.state[p / kLanes];
            const std::size_t l = p % kLanes;
            EXPECT_EQ(a.a[0][l], b.a[0][l]);
            EXPECT_EQ(a.radiance[0][l], b.radiance[0][l]);
            EXPECT_EQ(a.key[l], b.key[l]);
          }
          // Some of every guard happened.
          if (count == kTile) {
            if (k.update) {
              EXPECT_GT(cv.saturated, 0);
            }
            EXPECT_GT(cv.clamped, 0);
            EXPECT_LT(cv.lit, count);
          }
        }
      ++cases;
    }
  }
  EXPECT_EQ(cases, 192);
}

// One pixel by hand: the light and A of eq. (4) and the P of eq. (5), in fixed point.
TEST(StepKernel, OnePixelByHand) {
  Pixels px;
  px.model.resize(1);
  px.state.resize(1);
  ModelBlock& m = px.model[0];
  StateBlock& s = px.state[0];
  // V = 0.5 I, E = 0.05, scale 10000: V^-1 = 2 I, V^-1 E = 0.1.
  for (int c = 0; c < 3; ++c) {
    m.v_inv[4 * c][0] = 20000;
    m.v_inv_e[c][0] = 1000;
    s.a[c][0] = 4096;
    s.radiance[c][0] = 2048;  // 0.5 predicted
  }
  m.inv_distance[0] = 1.f / 1000.f;
  s.key[0] = 1;
  // Red 64: 0.251 of 0.5 predicted, A = 0.502. Green 255: clipped, A only rises.
  // Blue 10: 0.039 of 0.5, A would be 0.078, bounded to A / 4.
  px.tile.capture[0] = 64u | 255u << 8 | 10u << 16;
  px.tile.target[0] = 102u | 102u << 8 | 102u << 16;
  px.tile.distance[0] = 700.f;
  px.tile.key[0] = 1;
  StepConstants k;
  k.update = true;
  k.unscale = 1.f / 10000.f;
  Counts counts;
  update_reflectance(k, px.tile, px.state.data(), 0, 1, best_path(), counts);
  EXPECT_EQ(s.a[0][0], std::lround(64.f / 255.f / 0.5f * 4096.f));
  EXPECT_GE(s.a[1][0], 4096);
  EXPECT_EQ(s.a[2][0], 1024);
  EXPECT_EQ(counts.saturated, 1);
  project(k, px.tile, px.model.data(), px.state.data(), 0, 1, best_path(), counts);
  // P = (700 / 1000)^2 V^-1 (C / A - E) = 0.98 (0.4 / A - 0.05).
  const double a_r = s.a[0][0] / 4096.0;
  EXPECT_NEAR(px.tile.out[0] & 0xFF, 255 * 0.98 * (0.4 / a_r - 0.05), 0.6);
  EXPECT_EQ(px.tile.out[0] >> 16, 255u);  // 0.98 (0.4 / 0.25 - 0.05) > 1: clamped
  // The light a clamped P gives: (d / d(t))^2 V P + E = 0.5 / 0.49 + 0.05 in blue,
  // and q = C / A where P was not clamped... except that one clamped channel makes
  // the whole pixel use the model: red 0.5 / 0.49 P_red + 0.05.
  EXPECT_NEAR(s.radiance[2][0] / 4096.0, 0.5 / 0.49 + 0.05, 2e-3);
  EXPECT_NEAR(s.radiance[0][0] / 4096.0, 0.5 / 0.49 * (px.tile.out[0] & 0xFF) / 255.0 + 0.05, 4e-3);
  EXPECT_EQ(counts.lit, 1);
  EXPECT_EQ(counts.clamped, 1);
}

// The light a clamped P gives with colour cross-talk: the kernel derives V from the
// stored V^-1 (adjugate over determinant); compared here with V P / s + E from the
// unquantised V, for every path.
TEST(StepKernel, ClampedLightUsesTheInverseOfTheStoredMatrix) {
  Eigen::Matrix3f V;
  V << 0.62f, 0.09f, 0.03f, 0.11f, 0.58f, 0.07f, 0.02f, 0.14f, 0.55f;
  const Eigen::Vector3f E(0.04f, 0.05f, 0.03f);
  const Eigen::Matrix3f V_inv = V.inverse();
  const Eigen::Vector3f v_inv_e = V_inv * E;
  const float scale = 30000.f / std::max(V_inv.cwiseAbs().maxCoeff(), v_inv_e.cwiseAbs().maxCoeff());
  for (const Path path : {Path::single_lane, Path::portable, Path::avx2}) {
    if (!available(path)) continue;
    Pixels px;
    px.model.resize(1);
    px.state.resize(1);
    ModelBlock& m = px.model[0];
    for (int l = 0; l < kLanes; ++l) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) m.v_inv[3 * r + c][l] = static_cast<std::int16_t>(std::lround(V_inv(r, c) * scale));
        m.v_inv_e[r][l] = static_cast<std::int16_t>(std::lround(v_inv_e[r] * scale));
      }
      m.inv_distance[l] = 1.f / 1000.f;
      px.tile.distance[l] = 800.f;
      px.tile.key[l] = 1;
      // Saturated red on a white surface: green and blue want less than E gives
      // (P clamped at 0), and lane l asks for more red, up to past full power.
      const std::uint32_t red = 120u + 19u * static_cast<std::uint32_t>(l);
      px.tile.target[l] = red | 8u << 8 | 4u << 16;
    }
    StepConstants k;
    k.unscale = 1.f / scale;
    Counts counts;
    project(k, px.tile, px.model.data(), px.state.data(), 0, kLanes, path, counts);
    EXPECT_EQ(counts.clamped, kLanes);
    const float s = 0.8f * 0.8f;  // (d(t) / d)^2
    for (int l = 0; l < kLanes; ++l) {
      // P as the kernel clamped it, before rounding to bytes: recomputed here.
      const Eigen::Vector3f q(static_cast<float>(px.tile.target[l] & 0xFF) / 255.f, 8.f / 255.f, 4.f / 255.f);
      const Eigen::Vector3f p = (s * V_inv * (q - E)).cwiseMax(0.f).cwiseMin(1.f);
      const Eigen::Vector3f expected = V * p / s + E;
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(px.state[0].radiance[c][l] / 4096.0, expected[c], 1e-3) << "lane " << l << " channel " << c;
    }
  }
}

}  // namespace
}  // namespace fabmark::compensation::kernel
