// SPDX-License-Identifier: MIT
// The per-pixel arithmetic of one compensation step (compensator.hpp), on a tile of
// pixels whose camera inputs were gathered into planes, with the per-pixel model and
// state in blocks of kLanes pixels (structure of arrays inside a block, so one
// block is one vector load per field and the step streams a single array).
//
// Each function has one body written over N-lane vectors (GCC/Clang vector
// extensions, so it compiles to SSE2 on x86-64 and NEON on aarch64 without
// intrinsics), N = 1 for the lanes before the first and after the last whole
// vector. Path::single_lane runs every lane with N = 1: the scalar reference the
// vector paths are tested against bit for bit (the kernel files are built with
// -ffp-contract=off, so no path fuses multiply-adds).
//
// No branch depends on a pixel: clamps are min/max, guards are lane masks.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>

namespace fabmark::compensation::kernel {

static_assert(std::endian::native == std::endian::little, "RGB bytes are read and written as words");

inline constexpr int kLanes = 8;   // pixels per block: one AVX2 vector, two SSE2/NEON vectors
inline constexpr int kTile = 256;  // pixels per tile: the tile's planes stay in L1
inline constexpr std::uint16_t kNoRadiance = 0xFFFF;
inline constexpr float kFixed = 4096.f;  // A and the predicted light are 4.12 fixed point

// V and E of kLanes projector pixels as eq. (5) uses them; int16 times the
// compensator's matrix scale. V itself is not stored: where P is clamped the step
// needs the light V P + E, and that is q + V (P - P_unclamped) / s with V the
// inverse of the stored V^-1 (its adjugate over its determinant), computed in
// registers. The step is bound by memory traffic, and this halves the model (28
// bytes a pixel instead of 52); the light predicted is also exactly consistent
// with the V^-1 that computed P.
struct alignas(32) ModelBlock {
  std::int16_t v_inv[9][kLanes] = {};    // V^-1, row-major
  std::int16_t v_inv_e[3][kLanes] = {};  // V^-1 E, so eq. (5) is one 3x3 product
  float inv_distance[kLanes] = {};       // 1 / d, the calibration distance along the ray
};

// What the loop carries from step to step for kLanes projector pixels.
struct alignas(32) StateBlock {
  std::uint16_t a[3][kLanes];         // A(0) set by the compensator
  std::uint16_t radiance[3][kLanes];  // kNoRadiance: not lit by the last projection
  StateBlock() noexcept {
    for (auto& channel : a)
      for (auto& v : channel) v = 4096;
    for (auto& channel : radiance)
      for (auto& v : channel) v = kNoRadiance;
  }
  std::uint32_t key[kLanes] = {};  // surface key seen last step; 0 = none
};

// Camera inputs of up to kTile consecutive projector pixels, and the tile's outputs.
struct Tile {
  // RGB in bytes 0, 1, 2 of each word (as read from the interleaved camera image,
  // little endian); byte 3 is not read.
  std::uint32_t capture[kTile];
  std::uint32_t target[kTile];
  float distance[kTile];
  float cos_incidence[kTile];  // read only with StepConstants::foreshortening
  float prior[kTile];          // read only with StepConstants::prior: A(0) = a0 x this
  std::uint32_t key[kTile];
  float a_updated[3][kTile];  // A after eq. (4), before a surface change replaces it; where lit before
  std::uint32_t out[kTile];   // P as RGB in bytes 0, 1, 2; byte 3 zero
};

struct StepConstants {
  bool update = false;          // a capture of the previous projection is there
  bool reset_on_change = true;  // surface changed: A = a0 here (false: the caller's atlas decides)
  bool proposed = true;         // eq. (5) (false: eq. (3))
  bool foreshortening = false;
  bool prior = false;                           // A(0) per pixel: a0 times Tile::prior (the printed reflectance)
  float a0 = kFixed, a_min = 1, a_max = 65534;  // fixed point
  float ratio = 4, inv_ratio = 0.25f;
  float saturation = 254;
  float min_radiance = kFixed / 255;  // fixed point
  float unscale = 1;                  // 1 / matrix scale
  float plane_distance = 1000, min_cos = 0.15f;
};

struct Counts {
  int lit = 0, clamped = 0, saturated = 0, reset = 0;
};

// Which instantiation runs: every lane alone (the reference), 4-lane vectors
// (SSE2 on x86-64, NEON on aarch64), or 8-lane vectors where the CPU has AVX2.
enum class Path { single_lane, portable, avx2 };
[[nodiscard]] bool available(Path path) noexcept;
[[nodiscard]] Path best_path() noexcept;

// Eq. (4) for compact pixels [first, first + count), tile entries [0, count):
// A(t) = A(t-1) C(t) / L with L the light predicted for the last projection,
// bounded per step and overall; clipped captures only raise A; unlit channels keep
// A. Writes state A (rounded) and tile.a_updated (not rounded); with
// reset_on_change also the surface-change reset and the state key.
void update_reflectance(const StepConstants& k, Tile& tile, StateBlock* state, std::size_t first, int count, Path path,
                        Counts& counts) noexcept;

// Eq. (5) (or (3)) for the same pixels: P into tile.out, the predicted light into
// the state (none where there is no surface).
void project(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state, std::size_t first,
             int count, Path path, Counts& counts) noexcept;

// update_reflectance then project, pixel by pixel in one pass: the same results,
// for k.reset_on_change (no atlas between the two).
void update_and_project(const StepConstants& k, Tile& tile, const ModelBlock* model, StateBlock* state,
                        std::size_t first, int count, Path path, Counts& counts) noexcept;

// The surface test both functions use: a finite positive distance and a key.
inline bool has_surface(float distance, std::uint32_t key) noexcept {
  return distance > 0.f && distance < 1e30f && key != 0;
}

}  // namespace fabmark::compensation::kernel
