// SPDX-License-Identifier: MIT
#include "app/compensation/reflectance_atlas.hpp"

#include <algorithm>
#include <cmath>

namespace fabmark::compensation {

std::uint32_t surface_key(const Eigen::Vector3f& point_model, const Eigen::Vector3f& origin, float voxel_mm,
                          std::uint32_t object) noexcept {
  // Cells up to 1022, so 1 + the packed cells stays below 2^30 and the object's
  // two bits above it never carry into nothing (key 0).
  auto cell = [&](int axis) {
    const float f = std::floor((point_model[axis] - origin[axis]) / voxel_mm);
    return static_cast<std::uint32_t>(std::clamp(f, 0.f, 1022.f));
  };
  return 1u + (cell(0) | (cell(1) << 10) | (cell(2) << 20)) + ((object & 3u) << 30);
}

ReflectanceAtlas::ReflectanceAtlas(int capacity_log2)
    : slots_(std::size_t{1} << std::clamp(capacity_log2, 4, 28)), mask_(slots_.size() - 1) {}

std::size_t ReflectanceAtlas::slot(std::uint32_t key) const noexcept {
  // Fibonacci hashing spreads neighbouring voxels, whose keys differ in low bits.
  return static_cast<std::size_t>((static_cast<std::uint64_t>(key) * 0x9E3779B97F4A7C15ull) >> 32) & mask_;
}

const float* ReflectanceAtlas::find(std::uint32_t key) const noexcept {
  std::size_t s = slot(key);
  for (int probe = 0; probe < kMaxProbes; ++probe, s = (s + 1) & mask_) {
    if (slots_[s].key == key) return slots_[s].a;
    if (slots_[s].key == 0) return nullptr;
  }
  return nullptr;
}

bool ReflectanceAtlas::store(std::uint32_t key, const float* a) noexcept {
  std::size_t s = slot(key);
  for (int probe = 0; probe < kMaxProbes; ++probe, s = (s + 1) & mask_) {
    Slot& at = slots_[s];
    if (at.key == key || at.key == 0) {
      if (at.key == 0) ++size_;
      at.key = key;
      std::copy(a, a + 3, at.a);
      return true;
    }
  }
  return false;
}

void ReflectanceAtlas::clear() noexcept {
  for (Slot& s : slots_) s.key = 0;
  size_ = 0;
}

}  // namespace fabmark::compensation
