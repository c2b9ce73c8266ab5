// SPDX-License-Identifier: MIT
// The printed surface's glossy lobe (rig::Gloss) tabulated over cos(n, h), so the
// IR and RGB shading pay a table read instead of a pow() per pixel and source.
// 4096 steps: the lobe's slope is at most e * lobe at n.h = 1, so a step changes a
// lobe of e = 20 by 0.5 % of its peak, below a tenth of an 8-bit level.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "app/rig/virtual_world.hpp"

namespace fabmark::sim {

class SpecularTable {
 public:
  static constexpr int kSteps = 4096;
  SpecularTable() = default;
  explicit SpecularTable(const rig::Gloss& gloss) : on_(gloss.fresnel_f0 > 0) {
    for (int k = 0; k < kSteps; ++k)
      table_[static_cast<std::size_t>(k)] = static_cast<float>(gloss.lobe(static_cast<double>(k) / (kSteps - 1)));
  }
  [[nodiscard]] bool on() const noexcept { return on_; }
  // The lobe at n.h (without the cos of incidence, which the caller multiplies in).
  [[nodiscard]] float operator()(float n_dot_h) const noexcept {
    if (!(n_dot_h > 0)) return 0.f;
    const int k = std::min(static_cast<int>(n_dot_h * (kSteps - 1) + 0.5f), kSteps - 1);
    return table_[static_cast<std::size_t>(k)];
  }

 private:
  bool on_ = false;
  std::array<float, kSteps> table_{};
};

}  // namespace fabmark::sim
