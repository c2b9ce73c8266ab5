// SPDX-License-Identifier: MIT
// The genetic search's random numbers: splitmix64 (Steele, Lea and Flood, 2014),
// keyed by (seed, loop, family) so every child is the same whichever thread makes
// it, and a resumed run continues exactly where it stopped. The mappings to
// ranges and to a normal deviate are written out here, not taken from <random>,
// whose distributions differ between standard libraries.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace fabmark::placement {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) noexcept : state_(seed) {}
  Rng(std::uint64_t seed, std::uint64_t a, std::uint64_t b) noexcept
      : state_(Rng(Rng(seed ^ 0x6a09e667f3bcc909ULL).next() ^ a).next() ^ (b * 0x9e3779b97f4a7c15ULL)) {}

  std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // [0, 1)
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  // [0, n), n > 0 (Lemire's multiply-shift; the bias is below 2^-32 for our n)
  std::uint32_t below(std::uint32_t n) noexcept {
    return static_cast<std::uint32_t>(((next() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }
  bool chance(double p) noexcept { return uniform() < p; }
  // Standard normal by Box-Muller.
  double normal() noexcept {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace fabmark::placement
